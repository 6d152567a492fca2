// UDP endpoints for OSC: parsing and resolving HOST:PORT up front (so a bad --osc-out fails
// before streaming starts, naming the flag), a sender, and a receiver thread that hands every
// decoded message to a callback. Sockets are choreo's own (liblo only encodes and decodes), so
// a receiver binds exactly the address asked for, e.g. 127.0.0.1 only.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "live/osc_message.h"

namespace choreo {

struct OscEndpoint {
  std::string host;  // as given ("localhost", "127.0.0.1", "::1")
  int port = 0;
  std::vector<uint8_t> address;  // the resolved sockaddr, for sendto / bind
  std::string text() const;      // "HOST:PORT"
};

// "HOST:PORT", "[V6]:PORT", or for a receiver also "PORT" alone (= default_host). `flag` names
// the option in the error, e.g. "--osc-out". Throws choreo::Error (BadArgument) for a missing or
// out-of-range port and for a host that does not resolve. Port 0 (any free port) only when
// `allow_any_port`.
OscEndpoint parse_osc_endpoint(const std::string& text, const std::string& flag,
                               const std::string& default_host = "", bool allow_any_port = false);

class OscSender {
 public:
  explicit OscSender(const OscEndpoint& to);  // throws choreo::Error when no socket opens
  ~OscSender();
  OscSender(const OscSender&) = delete;
  OscSender& operator=(const OscSender&) = delete;

  // false with `error` set (e.g. "sendto 127.0.0.1:9000: Connection refused"); never throws:
  // a receiver that is not up yet must not stop a show.
  bool send(const std::vector<uint8_t>& packet, std::string& error);

 private:
  OscEndpoint to_;
  int fd_ = -1;
};

class OscReceiver {
 public:
  // The messages of one datagram (one bundle, or one message), in order.
  using OnPacket = std::function<void(const std::vector<OscMessage>&)>;
  using OnError = std::function<void(const std::string&)>;
  // Binds `at` (throws choreo::Error naming `flag` when it cannot) and starts a thread that
  // decodes every datagram; a malformed one goes to on_error with what was wrong (after the
  // messages read before the bad part, if any), the thread carries on.
  OscReceiver(const OscEndpoint& at, const std::string& flag, OnPacket on_packet,
              OnError on_error);
  ~OscReceiver();  // stops and joins the thread
  OscReceiver(const OscReceiver&) = delete;
  OscReceiver& operator=(const OscReceiver&) = delete;

  int port() const { return port_; }  // the bound port (the free one picked for port 0)

 private:
  void loop();
  int fd_ = -1;
  int port_ = 0;
  OnPacket on_packet_;
  OnError on_error_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace choreo

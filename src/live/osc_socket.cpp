#include "live/osc_socket.h"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "live/osc_wire.h"
#include "motion/error.h"

namespace choreo {

namespace {

const sockaddr* as_sockaddr(const std::vector<uint8_t>& a) {
  return reinterpret_cast<const sockaddr*>(a.data());
}

}  // namespace

std::string OscEndpoint::text() const {
  return host.find(':') != std::string::npos ? fmt::format("[{}]:{}", host, port)
                                             : fmt::format("{}:{}", host, port);
}

OscEndpoint parse_osc_endpoint(const std::string& text, const std::string& flag,
                               const std::string& default_host, bool allow_any_port) {
  const std::string expected = default_host.empty() ? "HOST:PORT, e.g. 127.0.0.1:9000"
                                                    : "PORT or HOST:PORT, e.g. 9000 or 0.0.0.0:9000";
  OscEndpoint e;
  std::string port_text;
  if (!text.empty() && text.front() == '[') {
    const size_t close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':')
      throw_bad_argument(fmt::format("{} '{}': expected {}", flag, printable(text), expected));
    e.host = text.substr(1, close - 1);
    port_text = text.substr(close + 2);
  } else {
    const size_t colon = text.rfind(':');
    if (colon == std::string::npos) {
      if (default_host.empty())
        throw_bad_argument(fmt::format("{} '{}': expected {}", flag, printable(text), expected));
      e.host = default_host;
      port_text = text;
    } else {
      e.host = text.substr(0, colon);
      port_text = text.substr(colon + 1);
    }
  }
  const int min_port = allow_any_port ? 0 : 1;
  char* end = nullptr;
  errno = 0;
  const long port = port_text.empty() ? -1 : std::strtol(port_text.c_str(), &end, 10);
  if (e.host.empty() || port_text.empty() || errno != 0 || *end != '\0' || port < min_port ||
      port > 65535)
    throw_bad_argument(fmt::format("{} '{}': expected {} with a port in {}..65535", flag,
                                   printable(text), expected, min_port));
  e.port = int(port);

  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_flags = AI_NUMERICSERV;
  addrinfo* found = nullptr;
  const int rc = getaddrinfo(e.host.c_str(), port_text.c_str(), &hints, &found);
  if (rc != 0 || !found)
    throw_bad_argument(fmt::format("{} '{}': cannot resolve host '{}': {}", flag, printable(text),
                                   printable(e.host), gai_strerror(rc)));
  const auto* bytes = reinterpret_cast<const uint8_t*>(found->ai_addr);
  e.address.assign(bytes, bytes + found->ai_addrlen);
  freeaddrinfo(found);
  return e;
}

OscSender::OscSender(const OscEndpoint& to) : to_(to) {
  fd_ = socket(as_sockaddr(to.address)->sa_family, SOCK_DGRAM, 0);
  if (fd_ < 0) throw_io(to.text(), fmt::format("cannot open a UDP socket: {}", std::strerror(errno)));
}

OscSender::~OscSender() {
  if (fd_ >= 0) close(fd_);
}

bool OscSender::send(const std::vector<uint8_t>& packet, std::string& error) {
  const ssize_t n = sendto(fd_, packet.data(), packet.size(), 0, as_sockaddr(to_.address),
                           socklen_t(to_.address.size()));
  if (n == ssize_t(packet.size())) return true;
  error = n < 0 ? fmt::format("sendto {}: {}", to_.text(), std::strerror(errno))
                : fmt::format("sendto {}: sent {} of {} bytes", to_.text(), n, packet.size());
  return false;
}

OscReceiver::OscReceiver(const OscEndpoint& at, const std::string& flag, OnPacket on_packet,
                         OnError on_error)
    : on_packet_(std::move(on_packet)), on_error_(std::move(on_error)) {
  fd_ = socket(as_sockaddr(at.address)->sa_family, SOCK_DGRAM, 0);
  if (fd_ < 0) throw_io(at.text(), fmt::format("cannot open a UDP socket: {}", std::strerror(errno)));
  if (bind(fd_, as_sockaddr(at.address), socklen_t(at.address.size())) != 0) {
    const int err = errno;
    close(fd_);
    throw_bad_argument(fmt::format("{} '{}': cannot listen there: {}", flag, at.text(),
                                   std::strerror(err)));
  }
  sockaddr_storage bound{};
  socklen_t len = sizeof bound;
  getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len);
  port_ = bound.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&bound)->sin6_port)
                                      : ntohs(reinterpret_cast<sockaddr_in*>(&bound)->sin_port);
  thread_ = std::thread([this] { loop(); });
}

OscReceiver::~OscReceiver() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  close(fd_);
}

void OscReceiver::loop() {
  std::vector<uint8_t> buffer(65536);
  std::vector<OscMessage> messages;
  while (!stop_) {
    pollfd p{fd_, POLLIN, 0};
    // A short poll so that the destructor's stop is seen quickly without a wake-up pipe.
    if (poll(&p, 1, /*timeout_ms=*/20) <= 0) continue;
    const ssize_t n = recv(fd_, buffer.data(), buffer.size(), 0);
    if (n < 0) continue;
    messages.clear();
    std::string error;
    const bool ok = decode_packet(buffer.data(), size_t(n), messages, error);
    if (!messages.empty()) on_packet_(messages);
    if (!ok && on_error_) on_error_(error);
  }
}

}  // namespace choreo

// The control messages `choreo live --osc-in` understands, applied to a running stream:
//   /choreo/sigma f   /choreo/temperature f   /choreo/seed i   /choreo/model s
//   /choreo/prompt s  /choreo/respond         /choreo/pause           /choreo/resume
//   /choreo/joints s  (σ for one body region only: "arms", "left-leg" ..., "all" or "")
// Numbers may come as i or f (Max and TouchOSC differ). Anything else, or the wrong arguments,
// is reported through the stream (logged, counted in stats().ignored_controls) and ignored.
#pragma once

#include <memory>

#include "live/live_stream.h"
#include "live/osc_message.h"
#include "live/osc_socket.h"

namespace choreo {

// Applies one message; false when it was ignored (the stream has been told why).
bool apply_control(LiveStream& stream, const OscMessage& message);

// A receiver thread on `at` feeding apply_control. Throws choreo::Error naming `flag` when the
// port cannot be bound.
class LiveControlServer {
 public:
  LiveControlServer(const OscEndpoint& at, const std::string& flag, LiveStream& stream);
  int port() const { return receiver_.port(); }

 private:
  OscReceiver receiver_;
};

}  // namespace choreo

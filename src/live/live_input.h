// A performer's pose stream for `choreo live --input-osc`: a receiver thread decodes every
// datagram in an input layout (aitoolbox or vmc, osc_layouts.h) for the model's joints, puts the
// pose back into the model's room (unit, up axis) and keeps the last seconds of frames with
// their arrival times, so that /choreo/respond and the partner mode can continue from them.
// Bad or short poses are logged (once per kind of error) and counted, never fatal.
//
//   LiveInput input(parse_osc_endpoint("9100", "--input-osc", "127.0.0.1", true), "--input-osc",
//                   OscLayout::AiToolbox, default_convention(OscLayout::AiToolbox), model.like());
//   Motion dancer = input.latest(model.lookback(), /*fps=*/35);   // resampled to the model's fps
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "live/live_frame.h"
#include "live/osc_layouts.h"
#include "live/osc_socket.h"
#include "motion/motion.h"

namespace choreo {

struct LiveInputStats {
  int64_t frames = 0;   // poses received and kept
  int64_t ignored = 0;  // bad or short poses, and datagrams that are not OSC
  std::string last_error;
};

class LiveInput {
 public:
  // Binds `at` (throws choreo::Error naming `flag` when it cannot). `like`: the model's
  // zero-frame Motion (Model::like()): its joints, unit and up axis.
  LiveInput(const OscEndpoint& at, const std::string& flag, OscLayout layout,
            const ReceiverConvention& from, const Motion& like,
            std::function<void(const std::string&)> log = nullptr);

  int port() const { return receiver_.port(); }
  // The performer's last `frames` frames at `fps`, oldest first (for each model frame time,
  // counting back from the newest pose, the pose that arrived nearest to it), in the model's
  // room; fewer when fewer seconds have arrived, none before the first pose.
  Motion latest(int frames, double fps) const;
  LiveInputStats stats() const;

 private:
  using Clock = std::chrono::steady_clock;
  void on_packet(const std::vector<OscMessage>& packet);
  void ignore(const std::string& error);

  OscLayout layout_;
  ReceiverConvention from_;
  Motion like_;
  LiveBody body_;
  std::function<void(const std::string&)> log_;
  mutable std::mutex mutex_;
  std::deque<std::pair<Clock::time_point, std::vector<float>>> poses_;  // (J, 3) each, in the room
  LiveInputStats stats_;
  std::vector<std::string> logged_;  // kinds of error already logged
  OscReceiver receiver_;             // last: its thread starts once the rest is built
};

}  // namespace choreo

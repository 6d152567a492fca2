#include "live/live_input.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace choreo {

namespace {

// Poses kept: ten seconds at up to 240 fps, more than any response reads (a VAE phrase).
constexpr size_t kMaxPoses = 2400;
constexpr double kKeepSeconds = 10;

}  // namespace

LiveInput::LiveInput(const OscEndpoint& at, const std::string& flag, OscLayout layout,
                     const ReceiverConvention& from, const Motion& like,
                     std::function<void(const std::string&)> log)
    : layout_(layout),
      from_(from),
      like_(like.slice(0, 0)),
      body_(live_body(like)),
      log_(std::move(log)),
      receiver_(
          at, flag, [this](const std::vector<OscMessage>& packet) { on_packet(packet); },
          [this](const std::string& error) { ignore(error); }) {}

void LiveInput::ignore(const std::string& error) {
  bool first = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.ignored;
    stats_.last_error = error;
    // The kind is the text before any numbers change it: the address and what was expected.
    const std::string kind = error.substr(0, error.find('('));
    if (std::find(logged_.begin(), logged_.end(), kind) == logged_.end()) {
      logged_.push_back(kind);
      first = true;
    }
  }
  // A sender with the wrong joint count sends it every frame: say it once.
  if (first && log_) log_(fmt::format("input: {}, ignored (said once)", error));
}

void LiveInput::on_packet(const std::vector<OscMessage>& packet) {
  LiveFrame frame;
  std::string error;
  if (!decode_layout_frame(layout_, body_, packet, frame, error)) {
    if (!error.empty()) ignore(error);
    return;
  }
  std::vector<float> room(size_t(like_.points) * 3);
  room_positions(frame, from_, like_, room.data());
  if (!std::all_of(room.begin(), room.end(), [](float v) { return std::isfinite(v); })) {
    ignore("a pose with a coordinate that is not finite");
    return;
  }
  const auto now = Clock::now();
  std::lock_guard<std::mutex> lock(mutex_);
  poses_.emplace_back(now, std::move(room));
  while (poses_.size() > kMaxPoses ||
         (poses_.size() > 1 &&
          std::chrono::duration<double>(now - poses_.front().first).count() > kKeepSeconds))
    poses_.pop_front();
  ++stats_.frames;
}

Motion LiveInput::latest(int frames, double fps) const {
  Motion out = like_;
  out.fps = fps;
  std::lock_guard<std::mutex> lock(mutex_);
  if (poses_.empty() || frames < 1 || !(fps > 0)) return out;
  const auto newest = poses_.back().first;
  const double span = std::chrono::duration<double>(newest - poses_.front().first).count();
  const int n = std::min(frames, 1 + int(std::floor(span * fps + 1e-9)));
  // Oldest first: model frame k stands at newest - (n - 1 - k) / fps; the pose nearest to it.
  size_t at = 0;
  for (int k = 0; k < n; ++k) {
    const auto t = newest - std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(double(n - 1 - k) / fps));
    while (at + 1 < poses_.size() && poses_[at + 1].first <= t) ++at;
    size_t pick = at;
    if (at + 1 < poses_.size() && poses_[at + 1].first - t < t - poses_[at].first) pick = at + 1;
    out.positions.insert(out.positions.end(), poses_[pick].second.begin(), poses_[pick].second.end());
  }
  out.frames = n;
  return out;
}

LiveInputStats LiveInput::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

}  // namespace choreo

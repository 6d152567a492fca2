#include "live/partner_live.h"

#include <chrono>
#include <cmath>

#include "live/frame_clock.h"
#include "live/live_frame.h"
#include "live/osc_wire.h"

namespace choreo {

PartnerLive::PartnerLive(const PartnerModel& model, std::shared_ptr<LiveInput> input, const OscEndpoint& out,
                         PartnerLiveOptions options)
    : model_(model), input_(std::move(input)), sender_(out), options_(std::move(options)) {
  fps_ = options_.fps > 0 ? options_.fps : model_.meta().fps;
}

PartnerLive::~PartnerLive() { stop(); }

void PartnerLive::start() {
  if (!thread_.joinable()) thread_ = std::thread([this] { loop(); });
}

void PartnerLive::stop() {
  stopping_ = true;
  if (thread_.joinable()) thread_.join();
}

PartnerLiveStats PartnerLive::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void PartnerLive::loop() {
  const PartnerMeta& meta = model_.meta();
  const double model_fps = meta.fps;
  const Motion& shape = meta.shape(other_role(options_.performer));
  const LiveBody body = live_body(shape);
  PartnerStream stream = model_.stream(options_.performer);
  FrameClock clock(fps_);
  Motion frame(1, shape.points, float(model_fps));
  frame.names = shape.names;
  frame.skeleton = shape.skeleton;
  frame.up = shape.up;
  frame.unit = shape.unit;
  LiveFrame previous, current;
  int64_t made = 0, first_tick = -1;
  double total_ms = 0;
  std::string last_logged;
  while (!stopping_) {
    const int64_t k = clock.wait_next();
    if (stopping_) break;
    // The model steps at its own rate, counted from the first tick a pose was there.
    const Motion latest = input_->latest(1, model_fps);
    if (latest.frames == 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.waiting;
      stats_.dropped = clock.dropped();
      continue;
    }
    if (first_tick < 0) first_tick = k;
    const double t = double(k - first_tick) / fps_ * model_fps;
    const int64_t due = int64_t(std::floor(t + 1e-9)) + 1;
    for (; made < due; ++made) {
      const auto began = std::chrono::steady_clock::now();
      frame.positions = stream.push(latest.at(0, 0));
      previous = made == 0 ? make_live_frame(frame, 0, options_.convention) : current;
      current = make_live_frame(frame, 0, options_.convention);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - began).count();
      total_ms += ms;
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.partner_frames;
      stats_.max_step_ms = std::max(stats_.max_step_ms, ms);
      stats_.mean_step_ms = total_ms / double(stats_.partner_frames);
    }
    // Between two model frames (a stream faster than the model): blend towards the newest.
    const double w = fps_ > model_fps ? t - std::floor(t + 1e-9) : 1.0;
    const LiveFrame shown = w < 1.0 && made > 1 ? blend_live_frames(previous, current, float(w)) : current;
    const auto bytes = encode_bundle(layout_messages(options_.layout, body, shown, clock.seconds(k), options_.actor));
    std::string error;
    const bool sent = sender_.send(bytes, error);
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.frames_sent;
    stats_.dropped = clock.dropped();
    if (!sent) {
      ++stats_.send_errors;
      stats_.last_error = error;
      if (error != last_logged && options_.log) options_.log(error);
      last_logged = error;
    }
  }
}

}  // namespace choreo

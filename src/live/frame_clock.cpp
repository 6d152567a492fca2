#include "live/frame_clock.h"

#include <cmath>
#include <thread>

namespace choreo {

FrameClock::FrameClock(double fps, Now now, SleepUntil sleep_until)
    : fps_(fps), now_(std::move(now)), sleep_until_(std::move(sleep_until)) {
  if (!sleep_until_) sleep_until_ = [](Clock::time_point t) { std::this_thread::sleep_until(t); };
}

FrameClock::Clock::time_point FrameClock::due(int64_t k) const {
  return t0_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(k / fps_));
}

int64_t FrameClock::wait_next() {
  if (frame_ < 0) {
    t0_ = now_();
    return frame_ = 0;
  }
  int64_t next = frame_ + 1;
  const auto now = now_();
  const auto period = std::chrono::duration<double>(1.0 / fps_);
  if (now - due(next) > period) {
    // Late by more than a frame: resume at the frame due now rather than rushing the missed
    // ones out back to back (a receiver would see the dancer jerk forward).
    const double behind = std::chrono::duration<double>(now - t0_).count() * fps_;
    const int64_t current = int64_t(std::floor(behind));
    dropped_ += current - next;
    next = current;
  }
  sleep_until_(due(next));
  return frame_ = next;
}

}  // namespace choreo

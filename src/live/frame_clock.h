// A steady frame clock: frame k is due at t0 + k / fps, so sleeping late never accumulates
// (sleeping one period per frame would drift by every wake-up's lateness). A wake-up more than
// one period late skips the frames it missed and counts them as dropped.
//
//   FrameClock clock(60.0);
//   for (;;) { clock.wait_next(); send(frame_for(clock.frame())); }
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>

namespace choreo {

class FrameClock {
 public:
  using Clock = std::chrono::steady_clock;
  // The time source and the sleep are injectable so the drop logic is testable without timing.
  using Now = std::function<Clock::time_point()>;
  using SleepUntil = std::function<void(Clock::time_point)>;

  explicit FrameClock(double fps, Now now = Clock::now, SleepUntil sleep_until = nullptr);

  // Sleeps until the next frame is due and returns its index (0 for the first call, which is
  // t0). When the wake-up is late by more than one period, the frames whose time has passed
  // are skipped: the returned index jumps and dropped() grows by the frames skipped.
  int64_t wait_next();

  int64_t frame() const { return frame_; }    // the index wait_next last returned
  int64_t dropped() const { return dropped_; }
  double fps() const { return fps_; }
  // Seconds since t0 of frame k's due time.
  double seconds(int64_t k) const { return double(k) / fps_; }

 private:
  Clock::time_point due(int64_t k) const;
  double fps_;
  Now now_;
  SleepUntil sleep_until_;
  Clock::time_point t0_{};
  int64_t frame_ = -1;
  int64_t dropped_ = 0;
};

}  // namespace choreo

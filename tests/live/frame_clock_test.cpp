// The frame clock's schedule and drop count, on a fake clock: no real time is measured.
#include "live/frame_clock.h"

#include <gtest/gtest.h>

namespace choreo {
namespace {

using Clock = FrameClock::Clock;

struct FakeTime {
  Clock::time_point now{};
  Clock::time_point last_sleep{};
};

FrameClock fake_clock(FakeTime& t, double fps) {
  return FrameClock(
      fps, [&t] { return t.now; },
      [&t](Clock::time_point until) {
        t.last_sleep = until;
        if (until > t.now) t.now = until;  // sleeping brings time to the due point
      });
}

std::chrono::microseconds us(double v) { return std::chrono::microseconds(int64_t(v)); }

TEST(FrameClock, OnTimeFramesAreScheduledFromTheStartNotFromEachWakeUp) {
  FakeTime t;
  FrameClock clock = fake_clock(t, 50.0);  // 20 ms
  const auto t0 = t.now;
  EXPECT_EQ(clock.wait_next(), 0);
  for (int k = 1; k <= 5; ++k) {
    t.now += us(3000);  // work of 3 ms per frame, then sleep
    EXPECT_EQ(clock.wait_next(), k);
    // Due at t0 + k * 20 ms exactly: the work time does not accumulate.
    EXPECT_EQ(t.last_sleep - t0, std::chrono::duration_cast<Clock::duration>(us(20000.0 * k)));
  }
  EXPECT_EQ(clock.dropped(), 0);
}

TEST(FrameClock, LateByLessThanAFrameDropsNothing) {
  FakeTime t;
  FrameClock clock = fake_clock(t, 50.0);
  clock.wait_next();
  t.now += us(35000);  // frame 1 was due at 20 ms: 15 ms late
  EXPECT_EQ(clock.wait_next(), 1);
  EXPECT_EQ(clock.dropped(), 0);
}

TEST(FrameClock, LateByMoreThanAFrameSkipsAndCountsTheMissedFrames) {
  FakeTime t;
  FrameClock clock = fake_clock(t, 50.0);
  clock.wait_next();
  t.now += us(95000);  // 95 ms: frames 1, 2, 3 have passed, frame 4 (80 ms) is the current one
  EXPECT_EQ(clock.wait_next(), 4);
  EXPECT_EQ(clock.dropped(), 3);
  EXPECT_EQ(clock.wait_next(), 5);
  EXPECT_EQ(clock.dropped(), 3);
}

}  // namespace
}  // namespace choreo

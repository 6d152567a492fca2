#include <gtest/gtest.h>

#include "motion/error.h"
#include "preprocess/resample.h"

namespace choreo {
namespace {

// One point whose x is the frame number: resampled x is the source time in frames.
Motion ramp(int frames, float fps) {
  Motion m(frames, 1, fps);
  for (int f = 0; f < frames; ++f) m.at(f, 0)[0] = float(f);
  return m;
}

TEST(PreprocessResampleTest, DownsamplesByInterpolatingLinearly) {
  const Motion out = resample(ramp(1197, 120.0f), 30.0f);
  EXPECT_EQ(out.frames, 300);  // floor(1196 / 4) + 1
  EXPECT_FLOAT_EQ(out.fps, 30.0f);
  for (int k = 0; k < out.frames; ++k) ASSERT_FLOAT_EQ(out.at(k, 0)[0], 4.0f * k);
  EXPECT_FALSE(out.has_mask());
}

TEST(PreprocessResampleTest, UpsamplesBetweenFrames) {
  const Motion out = resample(ramp(11, 10.0f), 25.0f);
  EXPECT_EQ(out.frames, 26);  // floor(10 * 2.5) + 1
  EXPECT_NEAR(out.at(1, 0)[0], 0.4f, 1e-6);
  EXPECT_NEAR(out.at(25, 0)[0], 10.0f, 1e-5);
}

TEST(PreprocessResampleTest, SampleIsValidOnlyWhenBothNeighboursAre) {
  Motion m = ramp(20, 120.0f);
  m.set_valid(5, 0, false);
  const Motion on_frames = resample(m, 30.0f);  // samples at source frames 0, 4, 8, ...
  EXPECT_FALSE(on_frames.has_mask());           // frame 5 is never used
  const Motion between = resample(m, 50.0f);    // sample k at source frame 2.4 k
  ASSERT_TRUE(between.has_mask());
  EXPECT_TRUE(between.is_valid(1, 0));   // 2.4: frames 2, 3
  EXPECT_FALSE(between.is_valid(2, 0));  // 4.8: frames 4, 5
  EXPECT_TRUE(between.is_valid(3, 0));   // 7.2: frames 7, 8
  EXPECT_EQ(between.missing_samples(), 1u);
}

TEST(PreprocessResampleTest, RejectsANonPositiveRate) {
  try {
    resample(ramp(3, 30.0f), 0.0f);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "resample: the target frame rate must be positive, got 0");
  }
}

}  // namespace
}  // namespace choreo

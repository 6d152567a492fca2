// The sampling controls' one owner (generate/sampling_controls.h): each range, its edges, NaN,
// and one message for every caller; the RNN's options checked by the same rows.
#include "generate/sampling_controls.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <utility>

#include "generate/rnn_generate.h"
#include "motion/error.h"
#include "test_support.h"

namespace choreo {
namespace {

TEST(SamplingControls, EachRangeHoldsItsEdgesAndRefusesTheRestInOneMessage) {
  for (const SamplingControl& c :
       {kSigma, kSigmaScale, kTemperature, kNoiseSeconds, kDriftSeconds}) {
    EXPECT_FALSE(control_error(c, c.min)) << c.name;
    EXPECT_FALSE(control_error(c, c.max)) << c.name;
    EXPECT_TRUE(control_error(c, -0.001)) << c.name;
    EXPECT_TRUE(control_error(c, c.max * 1.001)) << c.name;
    EXPECT_TRUE(control_error(c, std::nan(""))) << c.name;
    EXPECT_TRUE(control_error(c, std::numeric_limits<double>::infinity())) << c.name;
  }
  EXPECT_EQ(*control_error(kSigma, -1), "sigma must be in [0, 100], got -1");
  EXPECT_EQ(*control_error(kTemperature, 101), "temperature must be in [0, 100], got 101");
  EXPECT_EQ(*control_error(kSigmaScale, 0.5 - 1), "sigma_scale must be in [0, 100], got -0.5");
  EXPECT_EQ(*control_error(kNoiseSeconds, 4000), "noise_seconds must be in [0, 3600], got 4000");
  EXPECT_EQ(*control_error(kSigma, std::nan("")), "sigma must be in [0, 100], got nan");
  EXPECT_EQ(test::error_of([] { check_control(kSigma, 250); }),
            "sigma must be in [0, 100], got 250");
}

TEST(SamplingControls, TheRnnOptionsAreCheckedByTheSameRows) {
  EXPECT_NO_THROW(check_sampling_controls(RnnGenerateOptions{}));
  using Set = void (*)(RnnGenerateOptions&);
  const std::pair<Set, const char*> cases[] = {
      {[](RnnGenerateOptions& o) { o.temperature = 101; },
       "temperature must be in [0, 100], got 101"},
      {[](RnnGenerateOptions& o) { o.sigma_scale = -1; },
       "sigma_scale must be in [0, 100], got -1"},
      {[](RnnGenerateOptions& o) { o.noise_seconds = 3601; },
       "noise_seconds must be in [0, 3600], got 3601"},
      {[](RnnGenerateOptions& o) { o.drift_seconds = -2; },
       "drift_seconds must be in [0, 3600], got -2"},
  };
  for (const auto& [set, message] : cases) {
    RnnGenerateOptions o;
    set(o);
    EXPECT_EQ(test::error_of([&] { check_sampling_controls(o); }), message);
  }
}

}  // namespace
}  // namespace choreo

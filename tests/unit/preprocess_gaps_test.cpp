#include <gtest/gtest.h>

#include <cmath>

#include "motion/error.h"
#include "preprocess/gaps.h"

namespace choreo {
namespace {

// Two points over 10 frames: x = f (a line) for point 0, x = sin(f / 2) for point 1.
Motion two_tracks() {
  Motion m(10, 2, 100.0f);
  m.names = {"LINE", "WAVE"};
  for (int f = 0; f < m.frames; ++f) {
    m.at(f, 0)[0] = float(f);
    m.at(f, 0)[1] = 2.0f * f;
    m.at(f, 1)[0] = std::sin(f / 2.0f);
  }
  return m;
}

void drop(Motion& m, int point, int begin, int end) {
  for (int f = begin; f < end; ++f) {
    m.set_valid(f, point, false);
    for (int c = 0; c < 3; ++c) m.at(f, point)[c] = 0.0f;  // what a C3D reader stores there
  }
}

TEST(PreprocessGapsTest, LinearFillRestoresALineAndClearsTheMask) {
  Motion m = two_tracks();
  drop(m, 0, 3, 6);
  const GapReport r = fill_gaps(m, GapFill::Linear);
  ASSERT_EQ(r.markers.size(), 1u);
  EXPECT_EQ(r.markers[0].name, "LINE");
  EXPECT_EQ(r.markers[0].gaps, 1);
  EXPECT_EQ(r.markers[0].filled, 3);
  EXPECT_EQ(r.left_samples(), 0);
  EXPECT_FALSE(m.has_mask());
  for (int f = 3; f < 6; ++f) {
    EXPECT_FLOAT_EQ(m.at(f, 0)[0], float(f));
    EXPECT_FLOAT_EQ(m.at(f, 0)[1], 2.0f * f);
  }
}

TEST(PreprocessGapsTest, CubicFillIsExactOnALineAndCloserOnACurve) {
  Motion lin = two_tracks(), cub = two_tracks();
  for (Motion* m : {&lin, &cub}) {
    drop(*m, 0, 3, 6);
    drop(*m, 1, 3, 7);
  }
  fill_gaps(lin, GapFill::Linear);
  fill_gaps(cub, GapFill::Cubic);
  double err_lin = 0, err_cub = 0;
  for (int f = 3; f < 7; ++f) {
    if (f < 6) {
      EXPECT_NEAR(cub.at(f, 0)[0], float(f), 1e-5);
    }
    err_lin += std::abs(lin.at(f, 1)[0] - std::sin(f / 2.0));
    err_cub += std::abs(cub.at(f, 1)[0] - std::sin(f / 2.0));
  }
  EXPECT_LT(err_cub, err_lin / 2);
}

TEST(PreprocessGapsTest, LeadingAndTrailingGapsHoldTheNearestSample) {
  Motion m = two_tracks();
  drop(m, 0, 0, 2);
  drop(m, 0, 8, 10);
  const GapReport r = fill_gaps(m);
  ASSERT_EQ(r.markers.size(), 1u);
  EXPECT_EQ(r.markers[0].gaps, 2);
  EXPECT_EQ(r.markers[0].filled, 4);
  EXPECT_FLOAT_EQ(m.at(0, 0)[0], 2.0f);
  EXPECT_FLOAT_EQ(m.at(1, 0)[1], 4.0f);
  EXPECT_FLOAT_EQ(m.at(9, 0)[0], 7.0f);
}

TEST(PreprocessGapsTest, AMarkerWithNoValidSampleStaysInvalidAndIsReported) {
  Motion m = two_tracks();
  drop(m, 1, 0, 10);
  drop(m, 0, 4, 5);
  const GapReport r = fill_gaps(m);
  ASSERT_EQ(r.markers.size(), 2u);
  EXPECT_EQ(r.markers[1].name, "WAVE");
  EXPECT_EQ(r.markers[1].filled, 0);
  EXPECT_EQ(r.markers[1].left, 10);
  EXPECT_EQ(r.filled_samples(), 1);
  EXPECT_EQ(r.left_samples(), 10);
  ASSERT_TRUE(m.has_mask());
  EXPECT_EQ(m.missing_samples(), 10u);
  EXPECT_TRUE(m.is_valid(4, 0));
  EXPECT_EQ(r.describe(),
            "LINE: 1 gap, 1 sample filled\n"
            "WAVE: 1 gap, 0 samples filled, 10 left missing (no valid sample)\n");
}

TEST(PreprocessGapsTest, NothingToFill) {
  Motion m = two_tracks();
  const Motion before = m;
  const GapReport r = fill_gaps(m, GapFill::Cubic);
  EXPECT_TRUE(r.markers.empty());
  EXPECT_EQ(r.describe(), "no gaps\n");
  EXPECT_EQ(m.positions, before.positions);
}

TEST(PreprocessGapsTest, ParsesTheMethodName) {
  EXPECT_EQ(parse_gap_fill("cubic"), GapFill::Cubic);
  EXPECT_EQ(parse_gap_fill("linear"), GapFill::Linear);
  try {
    parse_gap_fill("spline");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "gap fill must be 'linear' or 'cubic', got 'spline'");
  }
}

}  // namespace
}  // namespace choreo

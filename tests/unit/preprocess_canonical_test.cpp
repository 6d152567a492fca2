#include <gtest/gtest.h>

#include <cmath>

#include "motion/error.h"
#include "preprocess/augment.h"
#include "preprocess/canonical.h"
#include "preprocess/facing.h"
#include "preprocess_fixtures.h"

namespace choreo {
namespace {

TEST(PreprocessCanonicalTest, CentringZeroesEachFramesHorizontalMean) {
  Motion m = test::walking_figure();
  const Motion before = m;
  const std::vector<FrameTransform> t = center_frames(m);
  ASSERT_EQ(t.size(), size_t(m.frames));
  for (int f = 0; f < m.frames; ++f) {
    double sx = 0, sz = 0;
    for (int p = 0; p < m.points; ++p) {
      sx += m.at(f, p)[0], sz += m.at(f, p)[2];
      ASSERT_EQ(m.at(f, p)[1], before.at(f, p)[1]);  // the vertical is untouched
    }
    ASSERT_NEAR(sx / m.points, 0.0, 1e-4);
    ASSERT_NEAR(sz / m.points, 0.0, 1e-4);
  }
  EXPECT_GT(std::abs(t[100].h1), 40.0f);  // the path moved 50 cm forward by then
  place_frames(m.positions.data(), m.frames, m.points, m.up, t);
  EXPECT_LT(test::max_abs_diff(m.positions, before.positions), 1e-4);
}

TEST(PreprocessCanonicalTest, CentringIgnoresMissingSamples) {
  Motion m(1, 3, 30.0f);
  m.positions = {0, 0, 0, 2, 5, 4, 1000, 0, 1000};
  m.set_valid(0, 2, false);
  const std::vector<FrameTransform> t = center_frames(m);
  EXPECT_FLOAT_EQ(t[0].h0, 1.0f);
  EXPECT_FLOAT_EQ(t[0].h1, 2.0f);
  EXPECT_EQ(m.positions, (std::vector<float>{-1, 0, -2, 1, 5, 2, 999, 0, 998}));
}

TEST(PreprocessCanonicalTest, OrientationRemovalGivesAConstantFacingAndIsUndone) {
  Motion m = test::walking_figure();
  const Motion before = m;
  const std::vector<FrameTransform> t = remove_orientation(m);
  const FacingGroups g = find_facing_groups(m);
  for (float yaw : facing_yaws(m, g.left, g.right)) ASSERT_NEAR(yaw, 0.0f, 1e-4);
  for (int f = 0; f < m.frames; ++f) ASSERT_NEAR(t[f].yaw, test::figure_yaw(f), 1e-4);
  // The rigid hips' left-right vector is the same in every frame: +x, the Y-up lateral-left.
  for (int f : {0, 77, 150}) {
    EXPECT_NEAR(m.at(f, 1)[0] - m.at(f, 2)[0], 20.0f, 1e-3);
    EXPECT_NEAR(m.at(f, 1)[2] - m.at(f, 2)[2], 0.0f, 1e-3);
  }
  place_frames(m.positions.data(), m.frames, m.points, m.up, t);
  EXPECT_LT(test::max_abs_diff(m.positions, before.positions), 1e-3);
}

TEST(PreprocessCanonicalTest, OrientationRemovalNeedsLeftAndRightPoints) {
  Motion m(4, 3, 30.0f);
  EXPECT_THROW(remove_orientation(m), Error);
}

TEST(PreprocessCanonicalTest, PlaceFramesHoldsTheLastTransform) {
  std::vector<float> data(3 * 3, 0.0f);  // 3 frames of one point at the origin
  place_frames(data.data(), 3, 1, UpAxis::Z, {{1, 2, 0}, {5, 6, 0}});
  EXPECT_EQ(data, (std::vector<float>{1, 2, 0, 5, 6, 0, 5, 6, 0}));
}

TEST(PreprocessCanonicalTest, UnitCubeFitsTheLongestSideAndInverts) {
  Motion m = test::walking_figure();
  m.skeleton = Skeleton{std::vector<int>(8, -1), std::vector<Vec3>(8, Vec3{10, 0, 0}), {}};
  const Motion before = m;
  const NormalizeFit fit = normalize_to_unit_cube(m);
  EXPECT_EQ(m.unit, Unit::Unknown);
  float lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
  for (size_t i = 0; i < m.positions.size(); ++i)
    lo[i % 3] = std::min(lo[i % 3], m.positions[i]),
           hi[i % 3] = std::max(hi[i % 3], m.positions[i]);
  float longest = 0;
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(lo[c], -hi[c], 1e-5);  // centred on the box
    longest = std::max(longest, hi[c] - lo[c]);
  }
  EXPECT_NEAR(longest, 1.0f, 1e-5);
  EXPECT_NEAR(m.skeleton->offsets[0][0], 10 * fit.scale, 1e-6);
  fit.invert(m.positions.data(), m.positions.size() / 3);
  EXPECT_LT(test::max_abs_diff(m.positions, before.positions), 1e-3);
}

TEST(PreprocessCanonicalTest, CentredFitStaysInTheCubeUnderAnyRotation) {
  Motion m = test::walking_figure();
  center_frames(m);
  const NormalizeFit fit = fit_unit_cube({m}, /*keep_horizontal_origin=*/true);
  EXPECT_EQ(fit.shift[0], 0.0f);
  EXPECT_EQ(fit.shift[2], 0.0f);
  fit.apply(m.positions.data(), m.positions.size() / 3);
  for (float theta : {0.3f, 1.0f, 2.5f, 4.0f}) {
    std::vector<float> rotated = m.positions;
    rotate_about_up(rotated.data(), m.frames, m.points, m.up, theta);
    for (float v : rotated) ASSERT_LE(std::abs(v), 0.5f + 1e-5f);
  }
}

TEST(PreprocessCanonicalTest, EmptyDataGetsTheIdentityFit) {
  const NormalizeFit fit = fit_unit_cube({});
  EXPECT_EQ(fit.scale, 1.0);
  EXPECT_EQ(fit.shift, (Vec3{0, 0, 0}));
}

}  // namespace
}  // namespace choreo

#include <gtest/gtest.h>

#include <cmath>

#include "preprocess/augment.h"
#include "preprocess_fixtures.h"

namespace choreo {
namespace {

TEST(PreprocessAugmentTest, RotationIsRightHandedAboutUp) {
  std::vector<float> y_up = {0, 7, 1};  // +z turns toward +x about +y
  rotate_about_up(y_up.data(), 1, 1, UpAxis::Y, float(M_PI / 2));
  EXPECT_NEAR(y_up[0], 1, 1e-6);
  EXPECT_EQ(y_up[1], 7);
  EXPECT_NEAR(y_up[2], 0, 1e-6);
  std::vector<float> z_up = {1, 0, 7};  // +x turns toward +y about +z
  rotate_about_up(z_up.data(), 1, 1, UpAxis::Z, float(M_PI / 2));
  EXPECT_NEAR(z_up[0], 0, 1e-6);
  EXPECT_NEAR(z_up[1], 1, 1e-6);
  EXPECT_EQ(z_up[2], 7);
}

TEST(PreprocessAugmentTest, RotationKeepsHeightAndRadiusAndUndoes) {
  Motion m = test::walking_figure(20);
  std::vector<float> x = m.positions;
  rotate_about_up(x.data(), m.frames, m.points, UpAxis::Y, 2.0f);
  for (size_t i = 0; i < x.size(); i += 3) {
    ASSERT_EQ(x[i + 1], m.positions[i + 1]);
    ASSERT_NEAR(std::hypot(x[i], x[i + 2]), std::hypot(m.positions[i], m.positions[i + 2]), 1e-3);
  }
  EXPECT_GT(test::max_abs_diff(x, m.positions), 1.0);
  rotate_about_up(x.data(), m.frames, m.points, UpAxis::Y, -2.0f);
  EXPECT_LT(test::max_abs_diff(x, m.positions), 1e-3);
}

TEST(PreprocessAugmentTest, OffsetMovesOnlyTheHorizontalAxes) {
  std::vector<float> y_up = {1, 2, 3, 4, 5, 6};
  offset_horizontal(y_up.data(), 2, 1, UpAxis::Y, 10, 20);
  EXPECT_EQ(y_up, (std::vector<float>{11, 2, 23, 14, 5, 26}));
  std::vector<float> z_up = {1, 2, 3};
  offset_horizontal(z_up.data(), 1, 1, UpAxis::Z, 10, 20);
  EXPECT_EQ(z_up, (std::vector<float>{11, 22, 3}));
}

TEST(PreprocessAugmentTest, RandomAnglesCoverTheCircleAndRepeatWithTheSeed) {
  std::mt19937 rng(7), again(7);
  double lo = 10, hi = -10;
  for (int i = 0; i < 2000; ++i) {
    const float theta = random_angle(rng);
    ASSERT_GE(theta, 0.0f);
    ASSERT_LT(theta, float(2 * M_PI));
    ASSERT_EQ(theta, random_angle(again));
    lo = std::min(lo, double(theta)), hi = std::max(hi, double(theta));
  }
  EXPECT_LT(lo, 0.05);
  EXPECT_GT(hi, 2 * M_PI - 0.05);
}

TEST(PreprocessAugmentTest, RandomHelpersApplyWhatTheyReturn) {
  std::mt19937 rng(3);
  std::vector<float> x = {0, 0, 1};
  const float theta = random_rotate_about_up(x.data(), 1, 1, UpAxis::Y, rng);
  EXPECT_NEAR(x[0], std::sin(theta), 1e-6);
  EXPECT_NEAR(x[2], std::cos(theta), 1e-6);
  std::vector<float> y = {0, 0, 0};
  const auto d = random_offset_horizontal(y.data(), 1, 1, UpAxis::Z, 1.0f, rng);
  EXPECT_EQ(y, (std::vector<float>{d[0], d[1], 0}));
  EXPECT_GE(d[0], 0.0f);
  EXPECT_LT(d[1], 1.0f);
}

}  // namespace
}  // namespace choreo

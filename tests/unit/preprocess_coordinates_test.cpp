#include <gtest/gtest.h>

#include <cmath>

#include "motion/error.h"
#include "preprocess/coordinates.h"
#include "preprocess_fixtures.h"

namespace choreo {
namespace {

Motion one_point(float x, float y, float z) {
  Motion m(1, 1, 30.0f);
  m.positions = {x, y, z};
  return m;
}

TEST(PreprocessCoordinatesTest, YUpToZUpIsTheDocumentedRotation) {
  Motion m = one_point(1, 2, 3);
  m.skeleton = Skeleton{{-1}, {Vec3{4, 5, 6}}, {}};
  convert_up_axis(m, UpAxis::Z);
  EXPECT_EQ(m.up, UpAxis::Z);
  EXPECT_EQ(m.positions, (std::vector<float>{1, -3, 2}));
  EXPECT_EQ(m.skeleton->offsets[0], (Vec3{4, -6, 5}));
  convert_up_axis(m, UpAxis::Y);
  EXPECT_EQ(m.up, UpAxis::Y);
  EXPECT_EQ(m.positions, (std::vector<float>{1, 2, 3}));
  EXPECT_EQ(m.skeleton->offsets[0], (Vec3{4, 5, 6}));
}

TEST(PreprocessCoordinatesTest, UpAxisConversionKeepsHandedness) {
  // The images of the basis vectors must still satisfy x × y = z (determinant +1), and the old
  // up direction must become the new up.
  Vec3 e[3];
  for (int i = 0; i < 3; ++i) {
    Motion m = one_point(i == 0, i == 1, i == 2);
    convert_up_axis(m, UpAxis::Z);
    e[i] = {m.positions[0], m.positions[1], m.positions[2]};
  }
  const Vec3 cross{e[0][1] * e[1][2] - e[0][2] * e[1][1], e[0][2] * e[1][0] - e[0][0] * e[1][2],
                   e[0][0] * e[1][1] - e[0][1] * e[1][0]};
  EXPECT_EQ(cross, e[2]);
  EXPECT_EQ(e[1], (Vec3{0, 0, 1}));  // Y-up's up is Z-up's up
}

TEST(PreprocessCoordinatesTest, SameUpAxisIsANoOp) {
  Motion m = one_point(1, 2, 3);
  convert_up_axis(m, UpAxis::Y);
  EXPECT_EQ(m.positions, (std::vector<float>{1, 2, 3}));
}

TEST(PreprocessCoordinatesTest, CentimetresToMillimetresMultipliesByTenKeepingProportions) {
  Motion m = test::walking_figure(5);
  m.skeleton =
      Skeleton{std::vector<int>{-1, 0, 0, 1, 2, 0, 0, 0}, std::vector<Vec3>(8, Vec3{1, 2, 3}), {}};
  const Motion before = m;
  convert_unit(m, Unit::Millimetre);
  EXPECT_EQ(m.unit, Unit::Millimetre);
  for (size_t i = 0; i < m.positions.size(); ++i)
    EXPECT_FLOAT_EQ(m.positions[i], before.positions[i] * 10);
  EXPECT_EQ(m.skeleton->offsets[3], (Vec3{10, 20, 30}));
  auto bone = [](const Motion& x, int a, int b) {
    const float* p = x.at(2, a);
    const float* q = x.at(2, b);
    return std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]);
  };
  const double ratio_before = bone(before, 1, 3) / bone(before, 0, 5);
  EXPECT_NEAR(bone(m, 1, 3) / bone(m, 0, 5), ratio_before, 1e-6);
  EXPECT_NEAR(bone(m, 1, 3), 10 * bone(before, 1, 3), 1e-3);
  convert_unit(m, Unit::Metre);
  EXPECT_NEAR(m.positions[1], before.positions[1] / 100, 1e-6);
}

TEST(PreprocessCoordinatesTest, UnknownUnitsAreRejected) {
  Motion m = one_point(1, 2, 3);
  try {
    convert_unit(m, Unit::Millimetre);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadArgument);
    EXPECT_STREQ(e.what(),
                 "cannot convert to mm: the motion's unit is unknown (give the source unit "
                 "explicitly)");
  }
  m.unit = Unit::Centimetre;
  try {
    convert_unit(m, Unit::Unknown);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "cannot convert from cm to an unknown unit: expected mm, cm or m");
  }
  EXPECT_EQ(m.positions, (std::vector<float>{1, 2, 3}));
}

}  // namespace
}  // namespace choreo

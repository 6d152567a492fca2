#include <gtest/gtest.h>

#include "motion/error.h"
#include "preprocess/coordinates.h"
#include "preprocess/facing.h"
#include "preprocess_fixtures.h"

namespace choreo {
namespace {

Motion named(const std::vector<std::string>& names) {
  Motion m(1, int(names.size()), 30.0f);
  m.names = names;
  return m;
}

TEST(PreprocessFacingTest, FindsHipsByTheKnownNames) {
  FacingGroups g = find_facing_groups(named({"Hips", "Shoulder_R", "UpperLeg_R", "UpperLeg_L"}));
  EXPECT_EQ(g.source, "hips");
  EXPECT_EQ(g.left, (std::vector<int>{3}));
  EXPECT_EQ(g.right, (std::vector<int>{2}));
  g = find_facing_groups(named({"hip", "rThigh", "lThigh"}));  // CMU
  EXPECT_EQ(g.left, (std::vector<int>{2}));
  g = find_facing_groups(named({"LFWT", "RFWT", "LBWT", "RBWT", "LFSH", "RFSH"}));  // Vicon 53
  EXPECT_EQ(g.source, "hips");
  EXPECT_EQ(g.left, (std::vector<int>{0, 2}));
  EXPECT_EQ(g.right, (std::vector<int>{1, 3}));
}

TEST(PreprocessFacingTest, FallsBackToShouldersThenMirroredNames) {
  FacingGroups g = find_facing_groups(named({"rShldr", "lShldr", "head"}));
  EXPECT_EQ(g.source, "shoulders");
  EXPECT_EQ(g.left, (std::vector<int>{1}));
  g = find_facing_groups(named({"LeftFoot", "RightFoot", "RPV", "LPV", "Knee.L", "Knee.R"}));
  EXPECT_EQ(g.source, "mirrored names");
  EXPECT_EQ(g.left, (std::vector<int>{0, 3, 4}));
  EXPECT_EQ(g.right, (std::vector<int>{1, 2, 5}));
}

TEST(PreprocessFacingTest, NamesTheExpectedPointsWhenNoneMatch) {
  EXPECT_FALSE(find_facing_groups(named({"v0", "v1", "v2"})).found());
  try {
    require_facing_groups(named({"v0", "v1"}), "take.json");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "take.json: cannot remove orientation: no left/right points found; expected hip "
                 "points (UpperLeg_L/UpperLeg_R, lThigh/rThigh, LFWT+LBWT/RFWT+RBWT), shoulder "
                 "points (Shoulder_L/Shoulder_R, lShldr/rShldr, LFSH/RFSH) or mirrored names "
                 "(Left*/Right*, L*/R*, *_L/*_R)");
  }
}

TEST(PreprocessFacingTest, MirrorPartnersPairLeftWithRightByName) {
  // Bandai-Namco's *_L/*_R, CMU's l*/r*, Mixamo's Left*/Right*; the midline keeps itself.
  EXPECT_EQ(mirror_partners(named({"Hips", "UpperLeg_R", "UpperLeg_L", "Head", "lThigh", "rThigh",
                                   "LeftHand", "RightHand"})),
            (std::vector<int>{0, 2, 1, 3, 5, 4, 7, 6}));
  EXPECT_TRUE(mirror_partners(named({"v0", "v1", "v2"})).empty());
}

TEST(PreprocessFacingTest, RecoversTheYawUnwrappedOverSeveralTurns) {
  Motion m = test::walking_figure(400);  // 20 rad: more than three turns
  const FacingGroups g = find_facing_groups(m);
  const std::vector<float> yaws = facing_yaws(m, g.left, g.right);
  ASSERT_EQ(yaws.size(), 400u);
  for (int f = 0; f < m.frames; ++f) ASSERT_NEAR(yaws[f], test::figure_yaw(f), 1e-4) << f;
}

TEST(PreprocessFacingTest, YawMeansTheSameInZUp) {
  Motion m = test::walking_figure(100);
  const FacingGroups g = find_facing_groups(m);
  const std::vector<float> y_up = facing_yaws(m, g.left, g.right);
  convert_up_axis(m, UpAxis::Z);
  const std::vector<float> z_up = facing_yaws(m, g.left, g.right);
  EXPECT_LT(test::max_abs_diff(y_up, z_up), 1e-4);
}

TEST(PreprocessFacingTest, AFrameWithoutObservedHipsHoldsThePreviousYaw) {
  Motion m = test::walking_figure(10);
  const FacingGroups g = find_facing_groups(m);
  m.set_valid(0, g.left[0], false);
  m.set_valid(5, g.right[0], false);
  const std::vector<float> yaws = facing_yaws(m, g.left, g.right);
  EXPECT_NEAR(yaws[0], test::figure_yaw(1), 1e-5);  // before the first measurable frame
  EXPECT_NEAR(yaws[5], test::figure_yaw(4), 1e-5);
  EXPECT_NEAR(yaws[6], test::figure_yaw(6), 1e-5);
}

}  // namespace
}  // namespace choreo

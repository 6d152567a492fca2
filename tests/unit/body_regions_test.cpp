// Body regions resolved on the real rigs and marker sets choreo reads: Bandai-Namco's and CMU's
// BVH skeletons, c3d.org's Vicon markers and the paper's 15 unnamed points; the exact error text
// for a region a take lacks.
#include "motion/body_regions.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "motion/io.h"
#include "motion/presets.h"
#include "test_support.h"

namespace choreo {
namespace {

std::set<std::string> names_of(const Motion& m, const std::vector<int>& points) {
  std::set<std::string> out;
  for (int p : points) out.insert(m.names[size_t(p)]);
  return out;
}

TEST(BodyRegions, BandaiNamcoRig) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion m = read_motion(test::shared_file("bandai-namco-1/dataset-1_dance-short_normal_001.bvh"));
  EXPECT_EQ(names_of(m, resolve_region(m, "left-arm")),
            (std::set<std::string>{"UpperArm_L", "LowerArm_L", "Hand_L"}));
  EXPECT_EQ(names_of(m, resolve_region(m, "right-leg")),
            (std::set<std::string>{"UpperLeg_R", "LowerLeg_R", "Foot_R", "Toes_R"}));
  EXPECT_EQ(names_of(m, resolve_region(m, "head")), (std::set<std::string>{"Neck", "Head"}));
  EXPECT_EQ(names_of(m, resolve_region(m, "torso")),
            (std::set<std::string>{"joint_Root", "Hips", "Spine", "Chest", "Shoulder_L", "Shoulder_R"}));
  EXPECT_EQ(resolve_region(m, "arms").size(), 6u);
  EXPECT_EQ(resolve_region(m, "legs").size(), 8u);
  // upper and lower split the body: together every point, no point in both.
  const std::vector<int> upper = resolve_region(m, "upper"), lower = resolve_region(m, "lower");
  std::vector<int> both;
  std::set_intersection(upper.begin(), upper.end(), lower.begin(), lower.end(), std::back_inserter(both));
  EXPECT_TRUE(both.empty());
  EXPECT_EQ(int(upper.size() + lower.size()), m.points);
  EXPECT_EQ(int(resolve_region(m, "all").size()), m.points);
}

TEST(BodyRegions, SubtreesFollowParentsInAnyOrder) {
  Skeleton s;
  // 0 <- 3 <- 1 <- 2, and 4 on the root: a child listed before its parent (a marker figure).
  s.parents = {-1, 3, 1, 0, 0};
  EXPECT_EQ(subtree_of(s, 3), (std::vector<char>{0, 1, 1, 1, 0}));
  EXPECT_EQ(subtree_of(s, 1), (std::vector<char>{0, 1, 1, 0, 0}));
  EXPECT_EQ(subtree_of(s, 0), (std::vector<char>{1, 1, 1, 1, 1}));
  s.parents = {-1, 2, 1};  // a cycle (malformed): ends, and names only what truly hangs below
  EXPECT_EQ(subtree_of(s, 0), (std::vector<char>{1, 0, 0}));
}

TEST(BodyRegions, CmuRigAndJointSubtrees) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion m = read_motion(test::shared_file("cmu-salsa/60_02_scaled.bvh"));
  const std::set<std::string> left = names_of(m, resolve_region(m, "left-arm"));
  EXPECT_EQ(left.size(), 13u);  // lShldr, lForeArm, lHand and its 10 finger joints
  EXPECT_TRUE(left.count("lShldr") && left.count("lHand") && left.count("lPinky2"));
  EXPECT_FALSE(left.count("lCollar"));  // the collar bone is the torso's
  EXPECT_EQ(names_of(m, resolve_region(m, "right-leg")),
            (std::set<std::string>{"rThigh", "rShin", "rFoot"}));
  EXPECT_EQ(names_of(m, resolve_region(m, "head")),
            (std::set<std::string>{"neck", "head", "leftEye", "rightEye"}));
  EXPECT_TRUE(names_of(m, resolve_region(m, "torso")).count("rButtock"));
  // A joint selects its subtree; a list is the union.
  EXPECT_EQ(names_of(m, resolve_region(m, "rForeArm")).size(), 12u);
  EXPECT_EQ(resolve_region(m, "rForeArm, legs").size(), 12u + 6u);
  EXPECT_EQ(names_of(m, resolve_region(m, "head")), names_of(m, resolve_region(m, "neck")));
}

TEST(BodyRegions, ViconMarkers) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion m = read_motion(test::shared_file("c3d-org/pc_real.c3d"));
  // c3d.org's gait markers: thigh, shank and foot clusters, pelvis, trunk, upper arm, forearm.
  EXPECT_EQ(names_of(m, resolve_region(m, "left-leg")),
            (std::set<std::string>{"LTH1", "LTH2", "LTH3", "LSK1", "LSK2", "LSK3", "LFT1", "LFT2", "LFT3"}));
  EXPECT_EQ(names_of(m, resolve_region(m, "right-arm")),
            (std::set<std::string>{"RAR1", "RAR2", "RAR3", "RFA1", "RFA2", "RFA3"}));
  EXPECT_EQ(names_of(m, resolve_region(m, "torso")),
            (std::set<std::string>{"RPV1", "RPV2", "RPV3", "RTA1", "RTA2", "RTA3"}));
  // The paper's 53-marker set by name.
  Motion vicon(1, int(vicon53_preset().names.size()), 30);
  vicon.names = vicon53_preset().names;
  const std::set<std::string> arm = names_of(vicon, resolve_region(vicon, "left-arm"));
  EXPECT_TRUE(arm.count("LELB") && arm.count("LOWR") && arm.count("LUPA") && arm.count("LFSH"));
  EXPECT_FALSE(arm.count("RELB"));
  const std::set<std::string> head = names_of(vicon, resolve_region(vicon, "head"));
  EXPECT_EQ(head, (std::set<std::string>{"LFHD", "RFHD", "LBHD", "RBHD", "ARIEL"}));
  EXPECT_TRUE(names_of(vicon, resolve_region(vicon, "legs")).count("RTOE"));
}

TEST(BodyRegions, PaperFifteenPointsHaveNoSides) {
  Motion m(1, 15, 35);
  m.names = web15_preset().names;
  EXPECT_EQ(resolve_region(m, "arms"), (std::vector<int>{3, 5, 9, 11}));
  EXPECT_EQ(resolve_region(m, "legs"), (std::vector<int>{6, 7, 12, 13}));
  EXPECT_EQ(resolve_region(m, "head"), (std::vector<int>{0, 2, 4, 8, 10}));
  const std::string e = test::error_of([&] { resolve_region(m, "left-arm"); });
  EXPECT_EQ(e,
            "unknown body region or joint 'left-arm': this take has the groups arms, legs, head, "
            "torso, upper, lower, all or any of its 15 joint names (e.g. 'v0', 'v1', 'v2')");
}

TEST(BodyRegions, BadSpecsAreClearErrors) {
  Motion m(1, 3, 30);
  m.names = {"Hips", "LeftArm", "RightArm"};
  EXPECT_EQ(test::error_of([&] { resolve_region(m, "wings"); }),
            "unknown body region or joint 'wings': this take has the groups arms, left-arm, "
            "right-arm, torso, upper, lower, all or any of its 3 joint names (e.g. 'Hips', "
            "'LeftArm', 'RightArm')");
  EXPECT_EQ(test::error_of([&] { resolve_region(m, " , "); }),
            "empty body region: name a group (e.g. arms, legs, head) or a joint");
  EXPECT_EQ(resolve_region(m, "ARMS"), (std::vector<int>{1, 2}));
  EXPECT_EQ(regions_of(m), (std::vector<std::string>{"arms", "left-arm", "right-arm", "torso", "upper", "lower", "all"}));
}

}  // namespace
}  // namespace choreo

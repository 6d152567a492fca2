// Measures of generated motion on real takes and on takes broken on purpose (frozen, stretched).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "eval/kinetic_fid.h"
#include "eval/motion_metrics.h"
#include "motion/error.h"
#include "motion/io.h"
#include "test_support.h"

namespace choreo {
namespace {

Motion cmu_take() { return read_motion(test::shared_file("cmu/60_10_scaled.bvh")); }

TEST(EvalMotion, RealAgainstItselfIsZeroDistanceAndUnitRatios) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion m = cmu_take();
  const ReferenceStats ref = reference_stats({&m});
  MotionEvaluation e = evaluate_motion(m, ref);
  EXPECT_NEAR(e.bone_length_spread_ratio, 1.0, 1e-9);
  EXPECT_NEAR(e.speed_ratio, 1.0, 1e-9);
  EXPECT_NEAR(e.acceleration_ratio, 1.0, 1e-9);
  EXPECT_NEAR(e.jerk_ratio, 1.0, 1e-9);
  ASSERT_TRUE(e.fid_k.has_value());
  EXPECT_NEAR(*e.fid_k, 0.0, 1e-3);
  EXPECT_DOUBLE_EQ(distance_to_source(m, m, 0), 0.0);
  // Real dance seldom drops under a tenth of its median speed.
  EXPECT_LT(e.stagnation, 0.2);
  EXPECT_GT(e.stats.mean_speed, 0.0);
  EXPECT_GT(e.stats.mean_jerk, e.stats.mean_acceleration);  // higher derivatives, larger numbers at 120 fps
}

TEST(EvalMotion, HeldOutHalfHasSmallerFidThanAFrozenTake) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion m = cmu_take();
  const Motion first = m.slice(0, m.frames / 2), second = m.slice(m.frames / 2, m.frames);
  const ReferenceStats ref = reference_stats({&first});
  Motion frozen = second;
  for (int f = 1; f < frozen.frames; ++f)
    std::copy_n(frozen.at(0, 0), frozen.points * 3, frozen.at(f, 0));
  const auto real = evaluate_motion(second, ref);
  const auto still = evaluate_motion(frozen, ref);
  ASSERT_TRUE(real.fid_k && still.fid_k);
  EXPECT_GT(*still.fid_k, *real.fid_k);
  EXPECT_NEAR(still.stagnation, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(still.speed_ratio, 0.0);
}

TEST(EvalMotion, RandomlyStretchedBoneHasLargeSpreadRatio) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion m = cmu_take();
  const ReferenceStats ref = reference_stats({&m});
  ASSERT_FALSE(ref.edges.empty());
  // Stretch the last bone (a leaf: moving its end moves nothing else) by a random factor per frame.
  Motion warped = m;
  const Edge& e = ref.edges.back();
  ASSERT_EQ(e.from.size(), 1u);
  ASSERT_EQ(e.to.size(), 1u);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> stretch(0.6f, 1.4f);
  for (int f = 0; f < warped.frames; ++f) {
    const float* a = warped.at(f, e.from[0]);
    float* b = warped.at(f, e.to[0]);
    const float s = stretch(rng);
    for (int k = 0; k < 3; ++k) b[k] = a[k] + (b[k] - a[k]) * s;
  }
  const auto r = evaluate_motion(warped, ref);
  EXPECT_GT(r.bone_length_spread_ratio, 3.0);
  EXPECT_GT(r.stats.bone_spread.back(), 0.1);
}

TEST(EvalMotion, DiversityIsMeanPairwiseDistance) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion a = cmu_take().slice(0, 100);
  Motion b = a, c = a;
  for (size_t i = 0; i < b.positions.size(); i += 3) b.positions[i] += 1.0f;
  for (size_t i = 1; i < c.positions.size(); i += 3) c.positions[i] += 2.0f;
  EXPECT_DOUBLE_EQ(diversity({&a, &a}), 0.0);
  // Pairs: a-b 1, a-c 2, b-c sqrt(5).
  EXPECT_NEAR(diversity({&a, &b, &c}), (1.0 + 2.0 + std::sqrt(5.0)) / 3.0, 1e-4);
  EXPECT_NEAR(distance_to_source(b.slice(10, 60), a, 10), 1.0, 1e-5);
  // As poses, b (moved along the floor) is a again; c (lifted) is not.
  ASSERT_EQ(a.up, UpAxis::Y);
  EXPECT_NEAR(diversity({&a, &b}, /*poses_only=*/true), 0.0, 1e-4);
  EXPECT_NEAR(diversity({&a, &b, &c}, true), (0.0 + 2.0 + 2.0) / 3.0, 1e-4);
}

TEST(EvalMotion, FootSkatingOnNamedFeet) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion m = read_motion(test::shared_file("bandai-namco-1/dataset-1_walk_normal_001.bvh"));
  const auto feet = foot_points(m);
  ASSERT_GE(feet.size(), 2u);
  for (int p : feet) SCOPED_TRACE(m.names[p]);
  const ReferenceStats ref = reference_stats({&m});
  const auto e = evaluate_motion(m, ref);
  ASSERT_TRUE(e.foot_skating.has_value());
  ASSERT_TRUE(e.foot_skating_ratio.has_value());
  EXPECT_NEAR(*e.foot_skating_ratio, 1.0, 1e-9);
  // Sliding the whole take sideways at 1 m/s (100 cm/s) makes planted feet skate.
  Motion slid = m;
  for (int f = 0; f < slid.frames; ++f)
    for (int p = 0; p < slid.points; ++p) slid.at(f, p)[0] += 100.0f * f / slid.fps;
  const auto s = evaluate_motion(slid, ref);
  EXPECT_GT(*s.foot_skating, *e.foot_skating + 50.0);
}

TEST(EvalMotion, NoFeetMeansNullSkating) {
  Motion m(50, 3, 30.0f);
  for (int f = 0; f < 50; ++f) m.at(f, 1)[0] = 1.0f + 0.01f * f;
  EXPECT_TRUE(foot_points(m).empty());
  const auto ref = reference_stats({&m});
  const auto j = to_json(evaluate_motion(m, ref));
  EXPECT_TRUE(j["foot_skating"].is_null());
  EXPECT_TRUE(j["distance_to_source"].is_null());
  EXPECT_TRUE(j["diversity"].is_null());
  EXPECT_FALSE(j["fid_k"].is_null());
}

TEST(EvalMotion, FrechetDistanceOfOneDimensionalGaussians) {
  // N(0, 1) vs N(1, 4): (0 - 1)² + 1 + 4 - 2·sqrt(1·4) = 2.
  EXPECT_NEAR(frechet_distance({0.0}, {1.0}, {1.0}, {4.0}), 2.0, 1e-12);
  // Diagonal 2-D: sum of the per-axis distances.
  EXPECT_NEAR(frechet_distance({0, 0}, {1, 0, 0, 9}, {0, 0}, {4, 0, 0, 1}), 1.0 + 4.0, 1e-9);
}

TEST(EvalMotion, MismatchedPointsIsAClearError) {
  Motion a(20, 3, 30.0f), b(20, 4, 30.0f);
  const auto ref = reference_stats({&a});
  try {
    evaluate_motion(b, ref);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "generated take has 4 points, the reference has 3");
  }
  a.names[1] = "LTOE";
  b = Motion(20, 3, 30.0f);
  b.names[1] = "RTOE";
  const auto named = reference_stats({&a});
  try {
    evaluate_motion(b, named);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "generated take: point 1 is 'RTOE', the reference's is 'LTOE'");
  }
  try {
    distance_to_source(a, a, 20);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "distance to source: start frame 20 is outside the source's 20 frames");
  }
}

}  // namespace
}  // namespace choreo

namespace choreo {
namespace {

// An arm of three points bending at the elbow between two angles (upper arm along +x, forearm
// turning in the x-y plane), plus a finger a twentieth of a forearm's length off the wrist:
// too short to count.
Motion bending_arm(int frames, double elbow_from_deg, double elbow_to_deg) {
  Motion m(frames, 4, 30.0f);
  m.edges = {{{0}, {1}}, {{1}, {2}}, {{2}, {3}}};
  for (int f = 0; f < frames; ++f) {
    const double t = frames > 1 ? double(f) / (frames - 1) : 0.0;
    const double elbow = (elbow_from_deg + t * (elbow_to_deg - elbow_from_deg)) * M_PI / 180.0;
    float* p = m.at(f, 0);
    p[0] = p[1] = p[2] = 0;
    m.at(f, 1)[0] = 1;
    // The forearm leaves the elbow at `elbow` from the way back to the shoulder (-x).
    m.at(f, 2)[0] = float(1 - std::cos(elbow));
    m.at(f, 2)[1] = float(std::sin(elbow));
    for (int k = 0; k < 3; ++k) m.at(f, 3)[k] = m.at(f, 2)[k] + (k == 1 ? 0.05f : 0.0f);
    // The whole arm drifts along z: a point that never moves is not part of the body.
    for (int p = 0; p < 4; ++p) m.at(f, p)[2] += 0.01f * float(f);
  }
  return m;
}

TEST(EvalMotionJoints, AJointBentBeyondTheReferencesRangeIsOffAndTinyBonesDoNotCount) {
  const Motion real = bending_arm(100, 60, 120);
  const ReferenceStats ref = reference_stats({&real});
  ASSERT_EQ(ref.joints.size(), 1u) << "the elbow; the finger is under a tenth of the longest bone";
  EXPECT_NEAR(ref.joints[0].low_deg, 60, 0.5);
  EXPECT_NEAR(ref.joints[0].high_deg, 120, 0.5);
  const MotionEvaluation same = evaluate_motion(real, ref);
  ASSERT_TRUE(same.joint_off_fraction.has_value());
  EXPECT_EQ(*same.joint_off_fraction, 0.0);
  // Folded shut: from 120 on to 180 degrees (a straight arm), and within the margin to 125.
  Motion folding = bending_arm(100, 60, 180);
  double expected = 0;
  for (int f = 0; f < 100; ++f) expected += 60 + f * 120.0 / 99 > 130 ? 1 : 0;
  EXPECT_NEAR(*evaluate_motion(folding, ref).joint_off_fraction, expected / 100, 1e-12);
  EXPECT_GT(expected, 30);
  // The finger, turned to point anywhere, changes nothing.
  Motion wiggling = real;
  for (int f = 0; f < wiggling.frames; ++f) wiggling.at(f, 3)[2] += 0.05f * float(f % 3);
  EXPECT_EQ(*evaluate_motion(wiggling, ref).joint_off_fraction, 0.0);
  EXPECT_TRUE(to_json(same).contains("joint_off_fraction"));
}

TEST(EvalMotionBaseline, RigidSkeletonScoresZeroSpreadMarkersTheirOwnAndFidHasARealBaseline) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion bvh = read_motion(test::shared_file("cmu/60_10_scaled.bvh"));
  const ReferenceStats ref = reference_stats({&bvh});
  const MotionEvaluation e = evaluate_motion(bvh, ref);
  EXPECT_LT(e.stats.raw_bone_spread, 1e-5);  // BVH bones never change length
  EXPECT_EQ(e.bone_off_fraction, 0.0);
  // Markers on skin move against each other: a real spread, the same for the take and itself.
  const Motion markers = read_motion(test::shared_file("mariel/mariel_selected_15x2000.json"));
  const ReferenceStats mref = reference_stats({&markers});
  const MotionEvaluation me = evaluate_motion(markers, mref);
  EXPECT_GT(me.stats.raw_bone_spread, 0.01);
  EXPECT_NEAR(me.bone_length_spread_ratio, 1.0, 1e-9);
  // Real against real (the two halves of the take): positive, and what every fid_k is read by.
  ASSERT_TRUE(ref.fid_k_baseline.has_value());
  EXPECT_GT(*ref.fid_k_baseline, 0.0);
  ASSERT_TRUE(e.fid_k_baseline.has_value());
  const nlohmann::json j = to_json(e);
  EXPECT_NEAR(j["fid_k_ratio"].get<double>(), *e.fid_k / *ref.fid_k_baseline, 1e-12);
  // A stretched figure: one bone twice as long in every frame is off in every frame.
  Motion stretched = bvh;
  const Edge& bone = ref.edges.back();
  for (int f = 0; f < stretched.frames; ++f)
    for (int k = 0; k < 3; ++k)
      stretched.at(f, bone.to[0])[k] =
          2 * stretched.at(f, bone.to[0])[k] - stretched.at(f, bone.from[0])[k];
  EXPECT_NEAR(evaluate_motion(stretched, ref).bone_off_fraction, 1.0, 1e-12);
}

TEST(EvalMotionBaseline, EdgesToAPointThatNeverMovesAreNotBones) {
  CHOREO_REQUIRE_SHARED_DATA();
  // Bandai-Namco's joint_Root stays at the origin while the hips travel away from it.
  const Motion take =
      read_motion(test::shared_file("bandai-namco-1/dataset-1_walk_normal_001.bvh"));
  const ReferenceStats ref = reference_stats({&take});
  EXPECT_EQ(int(ref.edges.size()), take.points - 2);
  EXPECT_LT(evaluate_motion(take, ref).stats.raw_bone_spread, 1e-5);
}

}  // namespace
}  // namespace choreo

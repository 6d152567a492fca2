// The dancer's body as fixed bone lengths and joint ranges: fitted on real takes, and generated
// frames projected onto it keep every length exactly while the bones keep their directions, or
// turn back into the joints' ranges where asked to.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "motion/error.h"
#include "motion/io.h"
#include "preprocess/axes.h"
#include "preprocess/body.h"
#include "preprocess/pipeline.h"
#include "test_support.h"

namespace choreo {
namespace {

double length(const float* f, int a, int b) {
  double s = 0;
  for (int k = 0; k < 3; ++k) s += (f[3 * a + k] - f[3 * b + k]) * (f[3 * a + k] - f[3 * b + k]);
  return std::sqrt(s);
}

// A three-bone chain 0 -> 1 -> 2 -> 3 with rigid lengths 1, 2, 0.5 and bending angles.
Motion chain(int frames) {
  Motion m(frames, 4, 30.0f);
  Skeleton s;
  s.parents = {-1, 0, 1, 2};
  s.offsets = {Vec3{0, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 2, 0}, Vec3{0, 0.5f, 0}};
  m.skeleton = s;
  const float len[3] = {1.0f, 2.0f, 0.5f};
  for (int f = 0; f < frames; ++f) {
    float x = 0, y = 0, a = 0;
    m.at(f, 0)[0] = m.at(f, 0)[1] = m.at(f, 0)[2] = 0;
    for (int b = 0; b < 3; ++b) {
      a += 0.3f * std::sin(0.1f * f + b);
      x += len[b] * std::sin(a);
      y += len[b] * std::cos(a);
      m.at(f, b + 1)[0] = x;
      m.at(f, b + 1)[1] = y;
      m.at(f, b + 1)[2] = 0;
    }
  }
  return m;
}

TEST(Body, FitsTheRigidLengthsOfASkeletonRootFirst) {
  const Motion m = chain(50);
  const BodyModel body = fit_body(m.positions.data(), m.frames, m, {});
  ASSERT_EQ(body.bones.size(), 3u);
  EXPECT_EQ(body.bones[0].parent, 0);
  EXPECT_EQ(body.bones[0].child, 1);
  EXPECT_EQ(body.bones[2].parent, 2);
  EXPECT_NEAR(body.bones[0].length, 1.0, 1e-5);
  EXPECT_NEAR(body.bones[1].length, 2.0, 1e-5);
  EXPECT_NEAR(body.bones[2].length, 0.5, 1e-5);
}

TEST(Body, ProjectionKeepsEveryBoneLengthExactlyAndItsDirection) {
  const Motion m = chain(50);
  const BodyModel body = fit_body(m.positions.data(), m.frames, m, {});
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.2f);
  std::vector<float> frame(m.at(10, 0), m.at(10, 0) + 12);
  for (float& v : frame) v += noise(rng);  // a generated frame: every bone stretched a little
  const std::vector<float> before = frame;
  ASSERT_GT(body_length_error(body, frame.data()), 0.01);
  project_onto_body(body, frame.data());
  EXPECT_LT(body_length_error(body, frame.data()), 1e-5);
  EXPECT_NEAR(length(frame.data(), 1, 2), 2.0, 1e-5);
  // The root stays; each bone points where the generated bone pointed.
  for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(frame[k], before[k]);
  for (const BodyBone& b : body.bones) {
    double dot = 0;
    for (int k = 0; k < 3; ++k)
      dot += (frame[3 * b.child + k] - frame[3 * b.parent + k]) *
             (before[3 * b.child + k] - before[3 * b.parent + k]);
    EXPECT_NEAR(dot / (length(frame.data(), b.parent, b.child) * length(before.data(), b.parent, b.child)),
                1.0, 1e-5);
  }
}

TEST(Body, LeavesOutBonesThatStretchInTheDataAndStaticPoints) {
  Motion m = chain(50);
  // Point 3 slides along its bone (a marker on skin): its length is not a body constant.
  for (int f = 0; f < m.frames; ++f)
    for (int k = 0; k < 3; ++k)
      m.at(f, 3)[k] = m.at(f, 2)[k] + (1.0f + 0.5f * std::sin(0.3f * f)) * (m.at(f, 3)[k] - m.at(f, 2)[k]);
  BodyModel body = fit_body(m.positions.data(), m.frames, m, {});
  ASSERT_EQ(body.bones.size(), 2u);
  for (const BodyBone& b : body.bones) EXPECT_NE(b.child, 3);
  body = fit_body(m.positions.data(), m.frames, m, /*static_points=*/{0});
  ASSERT_EQ(body.bones.size(), 1u);  // 0 -> 1 goes with the static root; 2 -> 3 stretches
  EXPECT_EQ(body.bones[0].parent, 1);
}

TEST(Body, StickFigureEdgesWithoutASkeletonFormASpanningTree) {
  Motion m = chain(50);
  m.skeleton.reset();
  // A triangle of edges 0-1, 1-2, 2-0: the walk keeps two of them.
  m.edges = {Edge{{0}, {1}}, Edge{{1}, {2}}, Edge{{2}, {0}}, Edge{{0, 1}, {3}}};
  const BodyModel body = fit_body(m.positions.data(), m.frames, m, {}, /*up=*/-1, /*max_spread=*/1.0);
  ASSERT_EQ(body.bones.size(), 2u);  // group edges are not bones; the loop is cut
}

TEST(Body, JsonRoundTripAndBadBonesAreClearErrors) {
  const Motion m = chain(20);
  const BodyModel body = fit_body(m.positions.data(), m.frames, m, {});
  const BodyModel back = BodyModel::from_json(body.to_json(), 4);
  ASSERT_EQ(back.bones.size(), body.bones.size());
  EXPECT_FLOAT_EQ(back.bones[1].length, body.bones[1].length);
  EXPECT_TRUE(BodyModel::from_json(nullptr, 4).empty());
  try {
    BodyModel::from_json(nlohmann::json::parse("[[0, 9, 1.0]]"), 4);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad bone [0,9,1.0]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("points below 4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(BodyModel::from_json(nlohmann::json::parse("[[0, 1, -1]]"), 4), Error);
}

double angle_deg(const float* f, int at, int a, int b) {
  double dot = 0;
  for (int k = 0; k < 3; ++k) dot += (f[3 * a + k] - f[3 * at + k]) * (f[3 * b + k] - f[3 * at + k]);
  return std::acos(dot / (length(f, at, a) * length(f, at, b))) * 180.0 / M_PI;
}

TEST(BodyJoints, BendsFitTheirRangeAndProjectionTurnsABoneBackIntoIt) {
  const Motion m = chain(200);
  // A chain of three bones bends at points 1 and 2, each bone against its parent bone; with an up
  // axis the first bone is measured against straight down too.
  BodyModel body = fit_body(m.positions.data(), m.frames, m, {});
  ASSERT_EQ(body.bends.size(), 2u);
  EXPECT_EQ(body.bends[0].bone, 1);
  EXPECT_EQ(body.bends[0].other, 0);
  EXPECT_TRUE(body.stars.empty());  // no point has two bones leaving it
  EXPECT_EQ(fit_body(m.positions.data(), m.frames, m, {}, /*up=*/1).bends.size(), 3u);
  // Each bone turns at most 0.3 rad from its parent: the angle between them runs from
  // 180 - 17.2° to 180°.
  for (const BodyBend& j : body.bends) {
    EXPECT_NEAR(j.low * 180 / M_PI, 180 - 0.3 * 180 / M_PI, 0.5);
    EXPECT_NEAR(j.high * 180 / M_PI, 180, 0.5);
  }
  // A real frame is inside: the joints leave it as it is.
  std::vector<float> frame(m.at(30, 0), m.at(30, 0) + 12);
  const std::vector<float> real = frame;
  project_onto_body(body, frame.data(), /*limit_joints=*/true);
  for (int k = 0; k < 12; ++k) EXPECT_NEAR(frame[k], real[k], 1e-5);
  // The last bone folded to 90° at point 2: lengths alone keep the fold; the joints open it to
  // the end of the range (widened by the margin) and keep the length.
  for (int k = 0; k < 3; ++k) frame[9 + k] = frame[6 + k];
  frame[9 + 2] += 0.5f;
  ASSERT_NEAR(angle_deg(frame.data(), 2, 1, 3), 90, 1e-3);
  std::vector<float> lengths_only = frame;
  project_onto_body(body, lengths_only.data());
  EXPECT_NEAR(angle_deg(lengths_only.data(), 2, 1, 3), 90, 1e-3);
  EXPECT_GT(body_joint_error(body, lengths_only.data()), 1.0);
  project_onto_body(body, frame.data(), /*limit_joints=*/true);
  EXPECT_LT(body_joint_error(body, frame.data()), 1e-5);
  EXPECT_NEAR(angle_deg(frame.data(), 2, 1, 3), (body.bends[1].low - kBendMargin) * 180 / M_PI, 1e-2);
  EXPECT_LT(body_length_error(body, frame.data()), 1e-5);
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(frame[k], real[k], 1e-5);  // the points before it stay
  // Straightened past 180 - 10°: a range that reaches the pole is open there.
  body.bends[1].high = float(M_PI - 0.05);
  std::vector<float> straight = {0, 0, 0, 0, 1, 0, 0, 3, 0, 0, 3.5f, 0};
  const std::vector<float> was = straight;
  project_onto_body(body, straight.data(), /*limit_joints=*/true);
  for (int k = 0; k < 12; ++k) EXPECT_NEAR(straight[k], was[k], 1e-5);
}

// Two bones leaving point 0, `spread` degrees of their angle over the frames, the pair turning
// about the vertical.
Motion fork(double spread) {
  Motion m(100, 3, 30.0f);
  Skeleton s;
  s.parents = {-1, 0, 0};
  s.offsets = {Vec3{0, 0, 0}, Vec3{0, 1, 0}, Vec3{1, 0, 0}};
  m.skeleton = s;
  for (int f = 0; f < m.frames; ++f) {
    const double a = (70 + spread * (f / 99.0 - 0.5)) * M_PI / 180, turn = 0.05 * f;
    m.at(f, 0)[0] = m.at(f, 0)[1] = m.at(f, 0)[2] = 0;
    m.at(f, 1)[0] = 0, m.at(f, 1)[1] = 1, m.at(f, 1)[2] = 0;
    m.at(f, 2)[0] = float(std::sin(a) * std::cos(turn));
    m.at(f, 2)[1] = float(std::cos(a));
    m.at(f, 2)[2] = float(std::sin(a) * std::sin(turn));
  }
  return m;
}

TEST(BodyJoints, BonesLeavingOnePointAtFixedAnglesTurnAsOneRigidStar) {
  EXPECT_TRUE(fit_body(fork(20).positions.data(), 100, fork(20), {}).stars.empty());  // they bend
  const Motion m = fork(0);
  const BodyModel body = fit_body(m.positions.data(), m.frames, m, {});
  ASSERT_EQ(body.stars.size(), 1u);
  EXPECT_EQ(body.stars[0].point, 0);
  EXPECT_EQ(body.stars[0].bones, (std::vector<int>{0, 1}));
  EXPECT_LT(body_star_error(body, m.at(50, 0)), 1e-4);  // real frames: rigid
  // The bones squeezed to 10° apart: lengths alone keep that; the star opens them to 70°,
  // splitting the difference.
  std::vector<float> frame = {0, 0, 0, 0, 1, 0, float(std::sin(0.1745)), float(std::cos(0.1745)), 0};
  std::vector<float> lengths_only = frame;
  project_onto_body(body, lengths_only.data());
  EXPECT_NEAR(angle_deg(lengths_only.data(), 0, 1, 2), 10, 0.01);
  EXPECT_GT(body_star_error(body, lengths_only.data()), 0.3);
  project_onto_body(body, frame.data(), /*limit_joints=*/true);
  EXPECT_NEAR(angle_deg(frame.data(), 0, 1, 2), 70, 0.01);
  EXPECT_LT(body_star_error(body, frame.data()), 1e-4);
  EXPECT_LT(body_length_error(body, frame.data()), 1e-5);
  EXPECT_NEAR(frame[4], std::cos(30 * M_PI / 180), 1e-3);  // the first bone gave up 30° of 60
  // A star at one point weighs its bones alike, whatever their lengths: with the second bone
  // three times as long, they still split the 60° evenly.
  Motion longer = m;
  for (int f = 0; f < longer.frames; ++f)
    for (int k = 0; k < 3; ++k) longer.at(f, 2)[k] *= 3;
  const BodyModel long_body = fit_body(longer.positions.data(), longer.frames, longer, {});
  ASSERT_EQ(long_body.stars.size(), 1u);
  std::vector<float> squeezed = {0, 0, 0, 0, 1, 0, 3 * float(std::sin(0.1745)), 3 * float(std::cos(0.1745)), 0};
  project_onto_body(long_body, squeezed.data(), /*limit_joints=*/true);
  EXPECT_NEAR(angle_deg(squeezed.data(), 0, 1, 2), 70, 0.01);
  EXPECT_NEAR(squeezed[4], std::cos(30 * M_PI / 180), 1e-3);
}

// fork(spread) with a third bone 2 -> 3 fixed to the pair: it turns with them about the vertical.
Motion fork_with_offset(double spread) {
  const Motion two = fork(spread);
  Motion m(two.frames, 4, 30.0f);
  Skeleton s;
  s.parents = {-1, 0, 0, 2};
  s.offsets = {Vec3{0, 0, 0}, Vec3{0, 1, 0}, Vec3{1, 0, 0}, Vec3{0, 0, 0.5f}};
  m.skeleton = s;
  for (int f = 0; f < m.frames; ++f) {
    for (int p = 0; p < 3; ++p)
      for (int k = 0; k < 3; ++k) m.at(f, p)[k] = two.at(f, p)[k];
    const double turn = 0.05 * f;
    m.at(f, 3)[0] = m.at(f, 2)[0] - float(0.5 * std::sin(turn));
    m.at(f, 3)[1] = m.at(f, 2)[1];
    m.at(f, 3)[2] = m.at(f, 2)[2] + float(0.5 * std::cos(turn));
  }
  return m;
}

TEST(BodyJoints, ABoneFurtherOutAtFixedAnglesToAStarTurnsWithItInsteadOfSwingingRoundItsParent) {
  const Motion m = fork_with_offset(0);
  const BodyModel body = fit_body(m.positions.data(), m.frames, m, {});
  ASSERT_EQ(body.stars.size(), 1u);
  EXPECT_EQ(body.stars[0].point, 0);
  EXPECT_EQ(body.stars[0].bones, (std::vector<int>{0, 1, 2}));  // bone 2 leaves point 2
  EXPECT_TRUE(fit_body(fork_with_offset(20).positions.data(), 100, fork_with_offset(20), {}).stars.empty());
  std::vector<float> frame(m.at(40, 0), m.at(40, 0) + 12);
  const std::vector<float> real = frame;
  EXPECT_LT(body_star_error(body, frame.data()), 1e-4);
  project_onto_body(body, frame.data(), /*limit_joints=*/true);
  for (int k = 0; k < 12; ++k) EXPECT_NEAR(frame[k], real[k], 1e-4);  // a real frame stays
  // The offset swung 90° round bone 1 (its parent bone), to u × v: its bend is the same, so the
  // bend alone keeps the swing. The star is fitted to all three bones' far ends, so the offset,
  // the shortest bone, turns back most of the way and bones 0 and 1 the rest: rigid again.
  double u[3], v[3];
  for (int k = 0; k < 3; ++k) u[k] = real[6 + k], v[k] = real[9 + k] - real[6 + k];  // |u| = 1
  const double swung[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  for (int k = 0; k < 3; ++k) frame[9 + k] = float(real[6 + k] + swung[k]);
  const auto swing = [&](const std::vector<float>& f) {
    double dot = 0;
    for (int k = 0; k < 3; ++k) dot += (f[9 + k] - f[6 + k]) * v[k];
    return std::acos(std::clamp(dot / 0.25, -1.0, 1.0)) * 180 / M_PI;
  };
  ASSERT_NEAR(swing(frame), 90, 1e-3);
  EXPECT_LT(body_joint_error(body, frame.data()), 1e-6);
  EXPECT_GT(body_star_error(body, frame.data()), 0.5);
  project_onto_body(body, frame.data(), /*limit_joints=*/true);
  EXPECT_LT(body_star_error(body, frame.data()), 1e-4);
  EXPECT_LT(swing(frame), 30);
  EXPECT_GT(swing(frame), 5);
  EXPECT_LT(body_length_error(body, frame.data()), 1e-5);
  // Stored and read back, the star keeps the bone further out.
  BodyModel back = BodyModel::from_json(body.to_json(), 4);
  back.read_joints(body.joints_to_json());
  ASSERT_EQ(back.stars.size(), 1u);
  EXPECT_EQ(back.stars[0].bones, body.stars[0].bones);
  // Bone 2 leaves the far end of bone 1, which is not in this star.
  try {
    back.read_joints(nlohmann::json::parse(R"({"up": -1, "bends": [], "stars": [[0, [0, 2], [[0, 1, 0], [0, 0, 1]]]]})"));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad star [0,[0,2]"), std::string::npos) << e.what();
  }
}

// A rigid pair leaving point 0 (up and to the right, turning about the vertical as in fork) and
// a third bone 0 -> 3, a leg swinging forward and back up to 40° in the pair's frame.
Motion pelvis_and_leg(int frames) {
  Motion m(frames, 4, 30.0f);
  Skeleton s;
  s.parents = {-1, 0, 0, 0};
  s.offsets = {Vec3{0, 0, 0}, Vec3{0, 1, 0}, Vec3{1, 0, 0}, Vec3{0, -1, 0}};
  m.skeleton = s;
  for (int f = 0; f < frames; ++f) {
    const double turn = 0.05 * f, swing = 40 * M_PI / 180 * std::sin(0.2 * f);
    const double c = std::cos(turn), sn = std::sin(turn);
    const double local[3][3] = {{0, 1, 0}, {1, 0, 0}, {0, -std::cos(swing), std::sin(swing)}};
    for (int k = 0; k < 3; ++k) m.at(f, 0)[k] = 0;
    for (int b = 0; b < 3; ++b) {  // turned about the vertical
      m.at(f, b + 1)[0] = float(local[b][0] * c - local[b][2] * sn);
      m.at(f, b + 1)[1] = float(local[b][1]);
      m.at(f, b + 1)[2] = float(local[b][0] * sn + local[b][2] * c);
    }
  }
  return m;
}

TEST(BodyJoints, TheRigidBonesAmongThoseLeavingAPointFormAStarWithoutTheOneThatSwings) {
  const Motion m = pelvis_and_leg(300);
  const BodyModel body = fit_body(m.positions.data(), m.frames, m, {});
  ASSERT_EQ(body.stars.size(), 1u);
  EXPECT_EQ(body.stars[0].bones, (std::vector<int>{0, 1}));
  // A real frame stays; the leg keeps its own direction when the pair is fitted.
  std::vector<float> frame(m.at(77, 0), m.at(77, 0) + 12);
  const std::vector<float> real = frame;
  project_onto_body(body, frame.data(), /*limit_joints=*/true);
  for (int k = 0; k < 12; ++k) EXPECT_NEAR(frame[k], real[k], 1e-4);
}

TEST(BodyJoints, JsonRoundTripAndBadJointsAreClearErrors) {
  const Motion m = fork(0);
  const BodyModel body = fit_body(m.positions.data(), m.frames, m, {}, /*up=*/1);
  BodyModel back = BodyModel::from_json(body.to_json(), 3);
  back.read_joints(body.joints_to_json());
  EXPECT_EQ(back.up, 1);
  ASSERT_EQ(back.bends.size(), body.bends.size());
  ASSERT_EQ(back.stars.size(), 1u);
  EXPECT_FLOAT_EQ(back.bends[1].high, body.bends[1].high);
  EXPECT_FLOAT_EQ(back.stars[0].rest[1][0], body.stars[0].rest[1][0]);
  back.read_joints(nullptr);
  EXPECT_FALSE(back.has_joints());
  const auto error = [&](const char* text) {
    try {
      back.read_joints(nlohmann::json::parse(text));
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // Bone 1's parent point is a root: it bends against straight down (-1), not against bone 0.
  EXPECT_NE(error(R"({"up": 1, "bends": [[1, 0, 0.1, 0.2]], "stars": []})").find("bad bend [1,0,0.1,0.2]"),
            std::string::npos);
  EXPECT_NE(error(R"({"up": 1, "bends": [[1, -1, 0.3, 0.2]], "stars": []})").find("over 2 bones"),
            std::string::npos);  // low > high
  EXPECT_NE(error(R"({"up": 1, "bends": [], "stars": [[1, [0, 1], [[1, 0, 0], [0, 1, 0]]]]})").find("bad star"),
            std::string::npos);  // the bones leave point 0
  EXPECT_NE(error(R"({"up": 1, "bends": [], "stars": [[0, [0, 1], [[1, 0, 0]]]]})").find("bad star"),
            std::string::npos);  // a direction short
  EXPECT_NE(error(R"({"up": 7, "bends": [], "stars": []})").find("up 7"), std::string::npos);
  EXPECT_NE(error("[]").find("expected {"), std::string::npos);
}

TEST(Body, RealBvhBonesAreRigidAndBandaiRootIsLeftOut) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion take = read_motion(test::shared_file("bandai-namco-1/dataset-1_dance-short_normal_001.bvh"));
  PipelineState st = fit_pipeline({take}, PipelineOptions{});
  const Prepared p = apply_pipeline(st, take);
  const BodyModel body = fit_body(p.data.data(), p.frames, take, st.static_points, up_index(st.up));
  // Every bone but the one from joint_Root (static, or travelling away from the hips).
  EXPECT_EQ(int(body.bones.size()), take.points - 2);
  double worst = 0;
  for (int f = 0; f < p.frames; f += 50) worst = std::max(worst, body_length_error(body, &p.data[size_t(f) * p.dims]));
  EXPECT_LT(worst, 1e-3);  // BVH bones are rigid: real frames already lie on the body
  // Joints: the hips (spine and legs) and the chest (neck and collars) are rigid stars; a real
  // frame pushed off by noise comes back to them and into every bend's range, and real frames
  // barely move.
  EXPECT_EQ(body.stars.size(), 2u);
  EXPECT_EQ(body.bends.size(), body.bones.size());  // the spine and legs against straight down
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  double pushed = 0, projected = 0, star_pushed = 0, star_projected = 0, moved = 0;
  for (int f = 0; f < p.frames; f += 50) {
    std::vector<float> frame(&p.data[size_t(f) * p.dims], &p.data[size_t(f + 1) * p.dims]);
    std::vector<float> same = frame;
    project_onto_body(body, same.data(), /*limit_joints=*/true);
    for (size_t k = 0; k < same.size(); ++k) moved = std::max(moved, double(std::abs(same[k] - frame[k])));
    for (float& v : frame) v += noise(rng);
    pushed = std::max(pushed, body_joint_error(body, frame.data()));
    star_pushed = std::max(star_pushed, body_star_error(body, frame.data()));
    project_onto_body(body, frame.data(), /*limit_joints=*/true);
    projected = std::max(projected, body_joint_error(body, frame.data()));
    star_projected = std::max(star_projected, body_star_error(body, frame.data()));
  }
  EXPECT_GT(pushed, 0.3);
  EXPECT_LT(projected, 0.02 * pushed);
  EXPECT_GT(star_pushed, 0.3);
  EXPECT_LT(star_projected, 1e-3);
  EXPECT_LT(moved, 0.01);
}


TEST(Body, CmuSalsaShoulderAndHipOffsetsTurnWithTheChestAndPelvis) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion take = read_motion(test::shared_file("cmu-salsa/60_02_scaled.bvh"));
  PipelineState st = fit_pipeline({take}, PipelineOptions{});
  const Prepared p = apply_pipeline(st, take);
  const BodyModel body = fit_body(p.data.data(), p.frames, take, st.static_points, up_index(st.up));
  const auto point = [&](const char* name) {
    return int(std::find(take.names.begin(), take.names.end(), name) - take.names.begin());
  };
  // The collar-to-shoulder and buttock-to-thigh offsets of the CMU skeleton keep their angles to
  // the chest's and the hips' bones: each rides on that star instead of swinging round its
  // parent bone.
  const auto star_of = [&](const char* from, const char* to) {
    for (const BodyStar& star : body.stars)
      for (int b : star.bones)
        if (body.bones[size_t(b)].parent == point(from) && body.bones[size_t(b)].child == point(to))
          return star.point;
    return -1;
  };
  EXPECT_EQ(star_of("rCollar", "rShldr"), point("chest"));
  EXPECT_EQ(star_of("lCollar", "lShldr"), point("chest"));
  EXPECT_EQ(star_of("rButtock", "rThigh"), point("hip"));
  EXPECT_EQ(star_of("lButtock", "lThigh"), point("hip"));
  EXPECT_EQ(star_of("rShldr", "rForeArm"), -1);  // the shoulder itself turns
  // Noisy real frames come back onto every star; real frames barely move.
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  double star_pushed = 0, star_projected = 0, moved = 0;
  for (int f = 0; f < p.frames; f += 50) {
    std::vector<float> frame(&p.data[size_t(f) * p.dims], &p.data[size_t(f + 1) * p.dims]);
    std::vector<float> same = frame;
    project_onto_body(body, same.data(), /*limit_joints=*/true);
    for (size_t k = 0; k < same.size(); ++k) moved = std::max(moved, double(std::abs(same[k] - frame[k])));
    for (float& v : frame) v += noise(rng);
    star_pushed = std::max(star_pushed, body_star_error(body, frame.data()));
    project_onto_body(body, frame.data(), /*limit_joints=*/true);
    star_projected = std::max(star_projected, body_star_error(body, frame.data()));
  }
  EXPECT_GT(star_pushed, 0.3);
  EXPECT_LT(star_projected, 1e-3);
  EXPECT_LT(moved, 0.01);
}

}  // namespace
}  // namespace choreo

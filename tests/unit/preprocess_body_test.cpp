// The dancer's body as fixed bone lengths: fitted on real takes, and generated frames projected
// onto it keep every length exactly while the bones keep their directions.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "motion/error.h"
#include "motion/io.h"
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
  const BodyModel body = fit_body(m.positions.data(), m.frames, m, {}, /*max_spread=*/1.0);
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

TEST(Body, RealBvhBonesAreRigidAndBandaiRootIsLeftOut) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion take = read_motion(test::shared_file("bandai-namco-1/dataset-1_dance-short_normal_001.bvh"));
  PipelineState st = fit_pipeline({take}, PipelineOptions{});
  const Prepared p = apply_pipeline(st, take);
  const BodyModel body = fit_body(p.data.data(), p.frames, take, st.static_points);
  // Every bone but the one from joint_Root (static, or travelling away from the hips).
  EXPECT_EQ(int(body.bones.size()), take.points - 2);
  double worst = 0;
  for (int f = 0; f < p.frames; f += 50) worst = std::max(worst, body_length_error(body, &p.data[size_t(f) * p.dims]));
  EXPECT_LT(worst, 1e-3);  // BVH bones are rigid: real frames already lie on the body
}

}  // namespace
}  // namespace choreo

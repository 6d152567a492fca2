// Points that never move (a BVH's dummy world root) stay out of the centring and the scale.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "preprocess/pipeline.h"

namespace choreo {
namespace {

// Point 0 sits at the origin for ever; points 1..3 are a 1-unit-tall body walking 50 units.
Motion walker_with_static_root() {
  Motion m(100, 4, 30.0f);
  for (int f = 0; f < m.frames; ++f) {
    const float x = 0.5f * f;
    const float body[3][3] = {{x, 0.0f, 0.0f}, {x + 0.2f, 1.0f, 0.1f}, {x - 0.2f, 0.5f, -0.1f}};
    for (int p = 1; p < 4; ++p) std::copy_n(body[p - 1], 3, m.at(f, p));
  }
  return m;
}

TEST(PipelineStaticPoints, AreFoundAndLeftOutOfTheScale) {
  Motion m = walker_with_static_root();
  PipelineState st = fit_pipeline({m}, PipelineOptions{});
  ASSERT_EQ(st.static_points, std::vector<int>{0});
  // The body is about 1 unit across; the 50-unit walk must not shrink it to a speck.
  EXPECT_GT(st.scale, 0.3);
  Prepared p = apply_pipeline(st, m);
  for (int f = 0; f < p.frames; ++f)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(p.data[size_t(f) * p.dims + k], 0.0f);
  for (float v : p.data) EXPECT_LE(std::fabs(v), 0.5f + 1e-5f);
}

TEST(PipelineStaticPoints, APointStillInNineTakesOfTenIsStatic) {
  // Like Bandai-Namco's joint_Root: at the origin in most takes, following the body in one.
  std::vector<Motion> takes(10, walker_with_static_root());
  for (int f = 0; f < takes[3].frames; ++f) takes[3].at(f, 0)[0] = 0.5f * f;
  PipelineState st = fit_pipeline(takes, PipelineOptions{});
  ASSERT_EQ(st.static_points, std::vector<int>{0});
  EXPECT_EQ(st.static_positions[0], (Vec3{0.0f, 0.0f, 0.0f}));
  EXPECT_GT(st.scale, 0.3);
  // Still in only 8 of 10: it is part of the body after all.
  takes[5] = takes[3];
  EXPECT_TRUE(fit_pipeline(takes, PipelineOptions{}).static_points.empty());
  // Fewer than 10 takes: it must be still in every one.
  takes.resize(4);
  EXPECT_TRUE(fit_pipeline(takes, PipelineOptions{}).static_points.empty());
}

TEST(PipelineStaticPoints, InvertPutsThemBackAndJsonKeepsThem) {
  Motion m = walker_with_static_root();
  for (int f = 0; f < m.frames; ++f) std::copy_n(std::array<float, 3>{3, 0, -2}.data(), 3, m.at(f, 0));
  PipelineState st = fit_pipeline({m}, PipelineOptions{});
  PipelineState back = PipelineState::from_json(st.to_json());
  ASSERT_EQ(back.static_points, st.static_points);
  Prepared p = apply_pipeline(back, m);
  Motion out = invert_pipeline(back, p.data.data(), p.frames, &p.transforms, m);
  for (int f = 0; f < m.frames; ++f)
    for (int q = 0; q < m.points; ++q)
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(out.at(f, q)[k], m.at(f, q)[k], 1e-4) << f << " " << q;
}

TEST(PipelineStaticPoints, OlderStateWithoutTheKeyLoads) {
  PipelineState st = fit_pipeline({walker_with_static_root()}, PipelineOptions{});
  nlohmann::json j = st.to_json();
  j.erase("static_points");
  j.erase("static_positions");
  EXPECT_TRUE(PipelineState::from_json(j).static_points.empty());
}

}  // namespace
}  // namespace choreo

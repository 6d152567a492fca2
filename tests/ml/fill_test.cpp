// Directed generation (generate/fill.h) with tiny models trained a few dozen steps on the
// paper's dancer: kept frames and joints are exact, a filled gap lies closer to the real frames
// than real poses from other moments do, keys are met, bad requests are clear errors.
#include <gtest/gtest.h>

#include <cmath>

#include "generate/fill.h"
#include "generate_test_models.h"
#include "models/model.h"
#include "motion/body_regions.h"
#include "motion/io.h"

namespace choreo {
namespace {

double point_error(const Motion& a, const Motion& b, int start, int end) {
  double sum = 0;
  int n = 0;
  for (int t = start; t < end; ++t)
    for (int p = 0; p < a.points; ++p) {
      double d2 = 0;
      for (int c = 0; c < 3; ++c) d2 += double(a.at(t, p)[c] - b.at(t, p)[c]) * (a.at(t, p)[c] - b.at(t, p)[c]);
      sum += std::sqrt(d2), ++n;
    }
  return sum / n;
}

// The gap filled with the dancer's own poses from another moment of the take: real poses at the
// wrong time, the "noise" a fill must beat.
double other_moment_error(const Motion& take, const Gap& g, int shift) {
  Motion wrong = take;
  for (int t = g.start; t < g.end; ++t)
    std::copy_n(take.at((t + shift) % take.frames, 0), size_t(take.points) * 3, wrong.at(t, 0));
  return point_error(wrong, take, g.start, g.end);
}

void expect_kept(const Motion& out, const Motion& take, const FillRequest& r) {
  ASSERT_EQ(out.frames, take.frames);
  ASSERT_EQ(out.names, take.names);
  for (int t = 0; t < take.frames; ++t) {
    bool in_gap = false;
    for (const Gap& g : r.gaps) in_gap = in_gap || (t >= g.start && t < g.end);
    for (int p = 0; p < take.points; ++p) {
      const bool made = in_gap && (r.joints.empty() || std::binary_search(r.joints.begin(), r.joints.end(), p));
      if (made) continue;
      for (int c = 0; c < 3; ++c) ASSERT_EQ(out.at(t, p)[c], take.at(t, p)[c]) << "frame " << t << " point " << p;
    }
  }
}

class Fill : public ::testing::TestWithParam<Family> {
 protected:
  void SetUp() override {
    CHOREO_REQUIRE_SHARED_DATA();
    take = read_motion(test::mariel_file()).slice(0, 400);
  }
  Motion take;
};

TEST_P(Fill, KeepsTheKnownFramesAndBeatsPosesFromOtherMoments) {
  const Model model = Model::load(test::tiny_model(GetParam()), "cpu");
  FillRequest r;
  r.gaps = {{100, 124}, {250, 280}};
  FillOptions o;
  o.count = 2;
  o.seed = 4;
  const std::vector<Motion> out = fill_motion(model, take, r, o);
  ASSERT_EQ(out.size(), 2u);
  for (const Motion& m : out) expect_kept(m, take, r);
  for (const Gap& g : r.gaps) {
    const double err = point_error(out[0], take, g.start, g.end);
    EXPECT_LT(err, other_moment_error(take, g, 97)) << g.start;
    EXPECT_LT(err, other_moment_error(take, g, 211)) << g.start;
    // No jump into or out of the gap bigger than the take's own largest step.
    double largest = 0;
    for (int t = 1; t < take.frames; ++t)
      for (int p = 0; p < take.points; ++p) {
        double d2 = 0;
        for (int c = 0; c < 3; ++c) d2 += double(take.at(t, p)[c] - take.at(t - 1, p)[c]) * (take.at(t, p)[c] - take.at(t - 1, p)[c]);
        largest = std::max(largest, std::sqrt(d2));
      }
    for (int t : {g.start, g.end})
      for (int p = 0; p < take.points; ++p) {
        double d2 = 0;
        for (int c = 0; c < 3; ++c) d2 += double(out[0].at(t, p)[c] - out[0].at(t - 1, p)[c]) * (out[0].at(t, p)[c] - out[0].at(t - 1, p)[c]);
        EXPECT_LE(std::sqrt(d2), largest) << "frame " << t << " point " << p;
      }
  }
}

TEST_P(Fill, RegionKeysAndChoices) {
  const Model model = Model::load(test::tiny_model(GetParam()), "cpu");
  FillRequest r;
  r.gaps = {{150, 190}};
  r.joints = resolve_region(take, "arms");
  // The end of an arm where the dancer had it 10 frames later, relative to the neck it hangs
  // from (v1): an arm's reach it can take.
  const int hand = r.joints.back(), neck = 1;
  Vec3 at{};
  for (int c = 0; c < 3; ++c) at[size_t(c)] = take.at(170, neck)[c] + take.at(180, hand)[c] - take.at(180, neck)[c];
  r.keys = {FillKey{170, hand, at, 0}};
  FillOptions o;
  o.count = 2;
  o.seed = 1;
  const std::vector<Motion> out = fill_motion(model, take, r, o);
  for (const Motion& m : out) {
    expect_kept(m, take, r);
    double d2 = 0;
    for (int c = 0; c < 3; ++c) d2 += double(m.at(170, hand)[c] - at[size_t(c)]) * (m.at(170, hand)[c] - at[size_t(c)]);
    EXPECT_LT(std::sqrt(d2), 0.02);  // the key met (the chain reaches it)
  }
  if (GetParam() == Family::Rnn || GetParam() == Family::SeqVae)
    EXPECT_GT(point_error(out[0], out[1], 150, 190), 0.0) << "two choices should differ";
}

TEST_P(Fill, WholeBodyKeysHoldTheInputsPose) {
  const Model model = Model::load(test::tiny_model(GetParam()), "cpu");
  FillRequest r;
  r.gaps = {{200, 260}};
  r.keys = {FillKey{230, -1, std::nullopt, 0}};
  const Motion out = fill_motion(model, take, r, FillOptions{}).front();
  for (int p = 0; p < take.points; ++p)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(out.at(230, p)[c], take.at(230, p)[c]);
  EXPECT_GT(point_error(out, take, 205, 225), 0.0);  // the stretches around it are made anew
}

INSTANTIATE_TEST_SUITE_P(Families, Fill, ::testing::Values(Family::SeqVae, Family::Rnn),
                         [](const auto& info) { return std::string(info.param == Family::Rnn ? "Rnn" : "SeqVae"); });

TEST(FillErrors, ModelAndRequestMismatches) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Model rnn = Model::load(test::tiny_model(Family::Rnn), "cpu");
  const Motion take = read_motion(test::mariel_file()).slice(0, 300);
  FillRequest r;
  r.gaps = {{0, 20}};
  EXPECT_EQ(test::error_of([&] { fill_motion(rnn, take, r, FillOptions{}); }),
            "the gap 0:20 starts the take: a rnn model continues the frames before a gap and there "
            "are none (a seq-vae model can fill it)");
  const Motion other = read_motion(test::shared_file("cmu/60_10_scaled.bvh"));
  r.gaps = {{40, 60}};
  EXPECT_EQ(test::error_of([&] { fill_motion(rnn, other, r, FillOptions{}); }),
            "the input has 43 points, the model has 15");
  Motion faster = take;
  faster.fps = 140;
  EXPECT_EQ(test::error_of([&] { fill_motion(rnn, faster, r, FillOptions{}); }),
            "the input is at 140 fps, the model dances at 35 fps: resample it first "
            "(choreo convert IN OUT --fps 35)");
  // A seq-vae fills a gap at the very start from what follows it.
  const Model vae = Model::load(test::tiny_model(Family::SeqVae), "cpu");
  r.gaps = {{0, 20}};
  const Motion start = fill_motion(vae, take, r, FillOptions{}).front();
  expect_kept(start, take, r);
}

TEST(FillBaselines, InterpolationIsExactOnAStraightMove) {
  Motion m(50, 2, 30);
  for (int t = 0; t < 50; ++t)
    for (int p = 0; p < 2; ++p) m.at(t, p)[0] = 0.1f * t + p, m.at(t, p)[1] = 1.0f;
  FillRequest r;
  r.gaps = {{10, 30}};
  const Motion lin = interpolate_motion(m, r, Interpolation::Linear);
  EXPECT_LT(point_error(lin, m, 0, 50), 1e-5);
  const Motion smooth = interpolate_motion(m, r, Interpolation::Smooth);
  EXPECT_GT(point_error(smooth, m, 10, 30), 0.01);  // eases in and out: not the straight move
}

}  // namespace
}  // namespace choreo

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "motion/error.h"
#include "preprocess/facing.h"
#include "preprocess/pipeline.h"
#include "preprocess_fixtures.h"

namespace choreo {
namespace {

// Largest difference over the samples that were observed in `original`.
double max_error_on_valid(const Motion& original, const Motion& back) {
  double worst = 0;
  for (int f = 0; f < original.frames; ++f)
    for (int p = 0; p < original.points; ++p)
      if (original.is_valid(f, p))
        for (int c = 0; c < 3; ++c)
          worst = std::max(worst, double(std::abs(original.at(f, p)[c] - back.at(f, p)[c])));
  return worst;
}

Motion figure_with_gaps() {
  Motion m = test::walking_figure();
  for (int f = 40; f < 47; ++f) m.set_valid(f, 6, false), m.at(f, 6)[0] = 0.0f;
  for (int f = 0; f < 3; ++f) m.set_valid(f, 2, false), m.at(f, 2)[1] = 0.0f;
  return m;
}

class PreprocessPipelineRoundTrip : public ::testing::TestWithParam<int> {};

TEST_P(PreprocessPipelineRoundTrip, InvertUndoesApply) {
  const int bits = GetParam();
  PipelineOptions o;
  o.center = bits & 1;
  o.remove_orientation = bits & 2;
  o.normalize = bits & 4;
  o.fill_gaps = true;
  const Motion take = figure_with_gaps();
  const PipelineState st = fit_pipeline({take}, o);
  const Prepared p = apply_pipeline(st, take);
  ASSERT_EQ(p.frames, take.frames);
  ASSERT_EQ(p.dims, take.points * 3);
  ASSERT_EQ(p.data.size(), size_t(p.frames) * p.dims);
  const Motion back = invert_pipeline(st, p.data.data(), p.frames, &p.transforms, take);
  EXPECT_EQ(back.names, take.names);
  EXPECT_EQ(back.unit, Unit::Centimetre);
  EXPECT_FALSE(back.has_mask());
  EXPECT_LT(max_error_on_valid(take, back), 1e-3);  // cm, values up to ~300
  if (o.normalize) {
    for (float v : p.data) ASSERT_LE(std::abs(v), 0.5f + 1e-5f);
  }
}

INSTANTIATE_TEST_SUITE_P(AllOptionCombinations, PreprocessPipelineRoundTrip,
                         ::testing::Range(0, 8));

TEST(PreprocessPipelineTest, CanonicalDataFacesForwardAtTheOrigin) {
  PipelineOptions o;
  o.remove_orientation = true;
  const Motion take = test::walking_figure();
  const PipelineState st = fit_pipeline({take}, o);
  const Prepared p = apply_pipeline(st, take);
  Motion canon = take;
  canon.positions = p.data;
  for (float yaw : facing_yaws(canon, st.facing_left, st.facing_right)) ASSERT_NEAR(yaw, 0, 1e-4);
  for (int f = 0; f < p.frames; ++f) {
    double s0 = 0, s1 = 0;
    for (int q = 0; q < take.points; ++q) s0 += canon.at(f, q)[0], s1 += canon.at(f, q)[2];
    ASSERT_NEAR(s0 / take.points, 0, 1e-5);
    ASSERT_NEAR(s1 / take.points, 0, 1e-5);
  }
  for (int f = 0; f < p.frames; ++f) ASSERT_NEAR(p.transforms[f].yaw, test::figure_yaw(f), 1e-4);
}

TEST(PreprocessPipelineTest, FitsOneScaleOverAllTakes) {
  const Motion small = test::walking_figure(50);
  Motion big = small;
  for (float& v : big.positions) v *= 2;
  const PipelineState st = fit_pipeline({small, big}, PipelineOptions{});
  const Prepared ps = apply_pipeline(st, small), pb = apply_pipeline(st, big);
  // The bigger take fills the cube; the smaller one keeps its relative size.
  auto height = [](const Prepared& p) {
    float lo = 1e9, hi = -1e9, extreme = 0;
    for (size_t i = 0; i < p.data.size(); ++i) {
      extreme = std::max(extreme, std::abs(p.data[i]));
      if (i % 3 == 1) lo = std::min(lo, p.data[i]), hi = std::max(hi, p.data[i]);
    }
    return std::pair{hi - lo, extreme};
  };
  EXPECT_NEAR(height(pb).second, 0.5f, 1e-5);
  EXPECT_LE(height(ps).second, 0.5f + 1e-5);
  EXPECT_NEAR(height(ps).first / height(pb).first, 0.5, 1e-4);
}

TEST(PreprocessPipelineTest, InvertWithoutTransformsLeavesTheTakeAtTheOrigin) {
  const Motion take = test::walking_figure(30);
  const PipelineState st = fit_pipeline({take}, PipelineOptions{});
  const Prepared p = apply_pipeline(st, take);
  const Motion back = invert_pipeline(st, p.data.data(), 10, nullptr, take);
  EXPECT_EQ(back.frames, 10);
  for (int f = 0; f < 10; ++f) {
    double s = 0;
    for (int q = 0; q < back.points; ++q) s += back.at(f, q)[0];
    ASSERT_NEAR(s / back.points, 0, 1e-4);
  }
}

TEST(PreprocessPipelineTest, TravelStepsWalkTheTakeBackToWhereItStood) {
  const Motion take = test::walking_figure();
  const PipelineState st = fit_pipeline({take}, PipelineOptions{});
  const Prepared p = apply_pipeline(st, take);
  for (const int point : {-1, 4}) {  // the centre, and one point of the figure
    const std::vector<float> steps = travel_steps(st, p.transforms, p.data.data(), point);
    ASSERT_EQ(steps.size(), size_t(p.frames) * 2);
    double walked = 0;
    for (int t = 1; t < p.frames; ++t) walked += std::hypot(steps[t * 2], steps[t * 2 + 1]);
    EXPECT_GT(walked / st.scale, 100.0) << "cm: the figure walks, and the steps add up";
    EXPECT_EQ(steps[0], steps[2]);  // the first frame repeats the second's step
    // The point's own step in the room: frame 7 to 8 (Y up: x and z are horizontal).
    const int q = point < 0 ? 0 : point;
    if (point >= 0)
      EXPECT_NEAR(steps[8 * 2 + 1], (take.at(8, q)[2] - take.at(7, q)[2]) * st.scale, 1e-4);
    // Walked from the first frame, the steps of frames 1.. put every frame back where it stood.
    TravelWalk exact(st, p.transforms[0], p.data.data(), point);
    const std::vector<FrameTransform> back =
        exact.walk(p.data.data() + p.dims, steps.data() + 2, p.frames - 1);
    ASSERT_EQ(back.size(), size_t(p.frames - 1));
    for (int t = 1; t < p.frames; ++t) {
      ASSERT_NEAR(back[t - 1].h0, p.transforms[t].h0, 1e-2) << t << " point " << point;
      ASSERT_NEAR(back[t - 1].h1, p.transforms[t].h1, 1e-2) << t << " point " << point;
      EXPECT_EQ(back[t - 1].yaw, p.transforms[0].yaw);
    }
  }
  // Steps that keep going one way lose their drift: after 10 drift times they barely move the
  // figure, while steps that go back and forth (the second axis) carry it as far as they did.
  std::vector<float> biased(size_t(600) * 2);
  for (int t = 0; t < 600; ++t) biased[t * 2] = 0.01f, biased[t * 2 + 1] = 0.01f * (t / 15 % 2 ? -1 : 1);
  StepFilter drift(/*seconds=*/2, /*fps=*/30, /*max_length=*/0);
  for (int t = 0; t < 600; ++t) drift.keep(&biased[t * 2]);
  EXPECT_GT(biased[2 * 2], 0.8 * 0.01);
  EXPECT_LT(std::abs(biased[599 * 2]), 0.05 * 0.01) << "the drift is taken off";
  double back_and_forth = 0;
  for (int t = 585; t < 600; ++t) back_and_forth += biased[t * 2 + 1];
  EXPECT_NEAR(std::abs(back_and_forth), 15 * 0.01, 0.3 * 15 * 0.01) << "the to and fro stays";
  // ... and none is longer than the longest kept, its direction kept.
  StepFilter longest(/*seconds=*/0, /*fps=*/30, /*max_length=*/0.5f);
  float leap[2] = {3.0f, 4.0f}, stroll[2] = {0.3f, 0.1f};
  longest.keep(leap);
  longest.keep(stroll);
  EXPECT_FLOAT_EQ(leap[0], 0.3f);
  EXPECT_FLOAT_EQ(leap[1], 0.4f);
  EXPECT_FLOAT_EQ(stroll[0], 0.3f);
  EXPECT_FLOAT_EQ(stroll[1], 0.1f);
  const std::vector<float> still(size_t(600) * p.dims, 0.0f);  // the pose does not move
  TravelWalk walk(st, FrameTransform{}, nullptr, -1);
  const std::vector<FrameTransform> a = walk.walk(still.data(), biased.data(), 300);
  const std::vector<FrameTransform> b = walk.walk(still.data(), biased.data() + 600, 300);  // goes on
  EXPECT_NEAR(b[0].h0 - a[299].h0, biased[300 * 2] / st.scale, 1e-4);
  // Frames taken back are walked again from where they started.
  ASSERT_TRUE(walk.rewind(10));
  const std::vector<FrameTransform> again = walk.walk(still.data(), biased.data() + 1180, 10);
  EXPECT_EQ(again.back().h0, b.back().h0);
  EXPECT_EQ(again.back().h1, b.back().h1);
  EXPECT_FALSE(walk.rewind(int(TravelWalk::kHistory) + 1));
  // A travelling RNN reads each row with its step beside it, times the gain.
  const std::vector<float> steps = travel_steps(st, p.transforms, p.data.data(), -1);
  const std::vector<float> rows = with_steps(p.data.data(), p.frames, p.dims, steps.data(), 3.0f);
  ASSERT_EQ(rows.size(), size_t(p.frames) * (p.dims + 2));
  EXPECT_EQ(rows[size_t(5) * (p.dims + 2) + 2], p.data[size_t(5) * p.dims + 2]);
  EXPECT_FLOAT_EQ(rows[size_t(5) * (p.dims + 2) + p.dims + 1], 3.0f * steps[5 * 2 + 1]);
}

TEST(PreprocessPipelineTest, RejectsMismatchedTakes) {
  const Motion take = test::walking_figure(10);
  EXPECT_THROW(fit_pipeline({}, PipelineOptions{}), Error);
  Motion other = take.select_points({0, 1, 2});
  try {
    fit_pipeline({take, other}, PipelineOptions{});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "training take 1: has different points from training take 0 (3 vs 8 "
                 "points, or other names)");
  }
  const PipelineState st = fit_pipeline({take}, PipelineOptions{});
  try {
    apply_pipeline(st, other);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "take: has 3 points, the pipeline expects 8");
  }
  Motion z = take;
  z.up = UpAxis::Z;
  try {
    apply_pipeline(st, z);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "take: is z-up, the pipeline expects y-up (convert it first)");
  }
  Motion mm = take;
  mm.unit = Unit::Millimetre;
  try {
    apply_pipeline(st, mm);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "take: is in mm, the pipeline expects cm (convert it first)");
  }
  try {
    fit_pipeline({take, mm}, PipelineOptions{});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "training take 1: is y-up in mm, training take 0 is y-up in cm "
                 "(convert them to one convention)");
  }
}

TEST(PreprocessPipelineTest, OrientationRemovalNeedsNamedSides) {
  PipelineOptions o;
  o.remove_orientation = true;
  try {
    fit_pipeline({Motion(5, 15, 35.0f)}, o);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("training take 0: cannot remove orientation: no "
                                          "left/right points found; expected hip points "
                                          "(UpperLeg_L/UpperLeg_R",
                                          0),
              0u)
        << e.what();
  }
}

TEST(PreprocessPipelineTest, StateSurvivesJson) {
  PipelineOptions o;
  o.remove_orientation = true;
  o.fill_gaps = false;
  const PipelineState st = fit_pipeline({test::walking_figure()}, o);
  const nlohmann::json j = nlohmann::json::parse(st.to_json().dump());
  const PipelineState back = PipelineState::from_json(j);
  EXPECT_EQ(back.options.remove_orientation, true);
  EXPECT_EQ(back.options.fill_gaps, false);
  EXPECT_EQ(back.options.center, true);
  EXPECT_EQ(back.up, UpAxis::Y);
  EXPECT_EQ(back.unit, Unit::Centimetre);
  EXPECT_EQ(back.points, 8);
  EXPECT_DOUBLE_EQ(back.scale, st.scale);
  EXPECT_EQ(back.shift, st.shift);
  EXPECT_EQ(back.facing_left, (std::vector<int>{1}));
  EXPECT_EQ(back.facing_right, (std::vector<int>{2}));
}

std::string from_json_error(const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json j = fit_pipeline({test::walking_figure(10)}, PipelineOptions{}).to_json();
  edit(j);
  try {
    PipelineState::from_json(j);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(PreprocessPipelineTest, FromJsonNamesTheBadKey) {
  EXPECT_EQ(from_json_error([](nlohmann::json& j) { j.erase("scale"); }),
            "pipeline state: missing key 'scale'");
  EXPECT_EQ(from_json_error([](nlohmann::json& j) { j["options"].erase("center"); }),
            "pipeline state: missing key 'options.center'");
  EXPECT_EQ(from_json_error([](nlohmann::json& j) { j["options"]["normalize"] = 1; }),
            "pipeline state: key 'options.normalize' must be a boolean, got 1");
  EXPECT_EQ(from_json_error([](nlohmann::json& j) { j["scale"] = "big"; }),
            "pipeline state: key 'scale' must be a number, got \"big\"");
  EXPECT_EQ(from_json_error([](nlohmann::json& j) { j["scale"] = -1; }),
            "pipeline state: key 'scale' must be a positive number, got -1");
  EXPECT_EQ(from_json_error([](nlohmann::json& j) {
              j["shift"] = {1, 2};
            }),
            "pipeline state: key 'shift' must hold 3 numbers, got 2");
  EXPECT_EQ(from_json_error([](nlohmann::json& j) { j["up"] = "x"; }),
            "pipeline state: key 'up' must be \"y\" or \"z\", got \"x\"");
  EXPECT_EQ(from_json_error([](nlohmann::json& j) { j["unit"] = "inch"; }),
            "pipeline state: key 'unit' must be mm, cm, m or unknown, got \"inch\"");
  EXPECT_EQ(from_json_error([](nlohmann::json& j) {
              j["facing_left"] = {99};
              j["facing_right"] = {1};
            }),
            "pipeline state: key 'facing_left' refers to point 99 of 8");
  EXPECT_EQ(from_json_error([](nlohmann::json& j) { j = nlohmann::json::array(); }),
            "pipeline state: missing key 'options'");
}

}  // namespace
}  // namespace choreo

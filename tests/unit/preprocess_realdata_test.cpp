// The preprocessing on real capture: Bandai-Namco BVH (cm, Y-up, 6 channels per joint), the CMU
// salsa take (120 fps, several turns), the c3d.org gait trial (mm, Z-up, gaps) and the paper's
// own 15-point slice.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "motion/error.h"
#include "motion/io.h"
#include "preprocess/canonical.h"
#include "preprocess/coordinates.h"
#include "preprocess/facing.h"
#include "preprocess/gaps.h"
#include "preprocess/pca.h"
#include "preprocess/pipeline.h"
#include "preprocess/resample.h"
#include "preprocess/windows.h"
#include "preprocess_fixtures.h"
#include "test_support.h"

namespace choreo {
namespace {

const char* kDance = "bandai-namco-1/dataset-1_dance-short_normal_001.bvh";
const char* kCmu = "cmu/60_10_scaled.bvh";
const char* kC3d = "c3d-org/pc_real.c3d";

Motion load(const std::string& relative) { return read_motion(test::shared_file(relative)); }

// Largest difference over the samples observed in `a`, and the largest |value| for scale.
std::pair<double, double> error_on_valid(const Motion& a, const Motion& b) {
  double worst = 0, largest = 0;
  for (int f = 0; f < a.frames; ++f)
    for (int p = 0; p < a.points; ++p)
      if (a.is_valid(f, p))
        for (int c = 0; c < 3; ++c) {
          worst = std::max(worst, double(std::abs(a.at(f, p)[c] - b.at(f, p)[c])));
          largest = std::max(largest, double(std::abs(a.at(f, p)[c])));
        }
  return {worst, largest};
}

void expect_round_trip(const Motion& take, const PipelineOptions& o) {
  const PipelineState st = fit_pipeline({take}, o);
  const Prepared p = apply_pipeline(st, take);
  for (float v : p.data) ASSERT_LE(std::abs(v), 0.5f + 1e-5f);
  const Motion back = invert_pipeline(st, p.data.data(), p.frames, &p.transforms, take);
  const auto [worst, largest] = error_on_valid(take, back);
  EXPECT_LT(worst, 2e-6 * largest + 1e-6) << "worst " << worst << " of " << largest;
}

TEST(PreprocessRealDataTest, PipelineRoundTripsBandaiNamco) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion take = load(kDance);
  PipelineOptions o;
  o.remove_orientation = true;
  expect_round_trip(take, o);
  EXPECT_EQ(find_facing_groups(take).source, "hips");
}

TEST(PreprocessRealDataTest, PipelineRoundTripsTheCmuTake) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion take = load(kCmu);
  PipelineOptions o;
  o.remove_orientation = true;
  expect_round_trip(take, o);
  o.remove_orientation = false;
  expect_round_trip(take, o);
}

TEST(PreprocessRealDataTest, PipelineRoundTripsTheC3dWithGaps) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion take = load(kC3d);
  ASSERT_EQ(take.missing_samples(), 228u);
  ASSERT_EQ(take.up, UpAxis::Z);
  PipelineOptions o;
  o.remove_orientation = true;  // by mirrored names (LPV/RPV, LAC/RAC, ...)
  expect_round_trip(take, o);
  EXPECT_EQ(find_facing_groups(take).source, "mirrored names");
}

TEST(PreprocessRealDataTest, CentringZeroesTheHorizontalMeanOnRealTakes) {
  CHOREO_REQUIRE_SHARED_DATA();
  for (const char* file : {kDance, kC3d}) {
    Motion m = load(file);
    fill_gaps(m);
    center_frames(m);
    const auto [h0, h1] = horizontal_axes(m.up);
    for (int f = 0; f < m.frames; ++f) {
      double s0 = 0, s1 = 0;
      for (int p = 0; p < m.points; ++p) s0 += m.at(f, p)[h0], s1 += m.at(f, p)[h1];
      ASSERT_NEAR(s0 / m.points, 0, 1e-3) << file << " frame " << f;
      ASSERT_NEAR(s1 / m.points, 0, 1e-3) << file << " frame " << f;
    }
  }
}

TEST(PreprocessRealDataTest, OrientationRemovalGivesAConstantFacing) {
  CHOREO_REQUIRE_SHARED_DATA();
  Motion m = load(kCmu);
  const FacingGroups g = find_facing_groups(m);
  ASSERT_EQ(g.source, "hips");
  const std::vector<float> before = facing_yaws(m, g.left, g.right);
  // The salsa lead turns: the unwrapped yaw travels most of a full turn (hips and shoulders
  // agree: about 1.6 rad at the start, 6.4 rad at the end).
  const auto [lo, hi] = std::minmax_element(before.begin(), before.end());
  EXPECT_GT(*hi - *lo, 1.5 * M_PI);
  const std::vector<FrameTransform> t = remove_orientation(m);
  for (float yaw : facing_yaws(m, g.left, g.right)) ASSERT_NEAR(yaw, 0.0f, 1e-4);
  // Unwrapped: no frame-to-frame jump near 2π.
  for (size_t f = 1; f < t.size(); ++f) ASSERT_LT(std::abs(t[f].yaw - t[f - 1].yaw), M_PI / 2);
}

TEST(PreprocessRealDataTest, UpAxisConversionKeepsTheFacingOfTheCmuTake) {
  CHOREO_REQUIRE_SHARED_DATA();
  Motion m = load(kCmu);
  const Motion before = m;
  const FacingGroups g = find_facing_groups(m);
  convert_up_axis(m, UpAxis::Z);
  EXPECT_LT(
      test::max_abs_diff(facing_yaws(m, g.left, g.right), facing_yaws(before, g.left, g.right)),
      1e-4);
  convert_up_axis(m, UpAxis::Y);
  EXPECT_EQ(m.positions, before.positions);
}

TEST(PreprocessRealDataTest, CentimetresToMillimetresOnBandaiNamco) {
  CHOREO_REQUIRE_SHARED_DATA();
  Motion m = load(kDance);
  if (m.unit == Unit::Unknown) m.unit = Unit::Centimetre;  // the dataset's documented unit
  const Motion before = m;
  convert_unit(m, Unit::Millimetre);
  auto length = [](const Motion& x, int f, const char* a, const char* b) {
    const float* p = x.at(f, x.point_index(a));
    const float* q = x.at(f, x.point_index(b));
    return std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]);
  };
  const double thigh = length(before, 100, "UpperLeg_L", "LowerLeg_L");
  const double arm = length(before, 100, "UpperArm_R", "LowerArm_R");
  ASSERT_GT(thigh, 10);  // centimetres
  EXPECT_NEAR(length(m, 100, "UpperLeg_L", "LowerLeg_L"), 10 * thigh, 1e-3 * thigh);
  EXPECT_NEAR(
      length(m, 100, "UpperLeg_L", "LowerLeg_L") / length(m, 100, "UpperArm_R", "LowerArm_R"),
      thigh / arm, 1e-5);
  ASSERT_TRUE(m.skeleton.has_value());
  EXPECT_FLOAT_EQ(m.skeleton->offsets[3][1], 10 * before.skeleton->offsets[3][1]);
}

TEST(PreprocessRealDataTest, ResamplesTheCmuTakeTo30Fps) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion m = load(kCmu);
  ASSERT_EQ(m.frames, 1197);
  const Motion out = resample(m, 30.0f);
  EXPECT_EQ(out.frames, 300);
  EXPECT_FLOAT_EQ(out.fps, 30.0f);
  EXPECT_EQ(out.positions.size(), size_t(300) * m.points * 3);
  for (int k : {0, 7, 299})
    for (int c = 0; c < 3; ++c) EXPECT_EQ(out.at(k, 5)[c], m.at(4 * k, 5)[c]);
}

TEST(PreprocessRealDataTest, FillsTheC3dGaps) {
  CHOREO_REQUIRE_SHARED_DATA();
  Motion m = load(kC3d);
  const GapReport r = fill_gaps(m, GapFill::Cubic);
  EXPECT_EQ(r.filled_samples() + r.left_samples(), 228);
  EXPECT_EQ(m.missing_samples(), size_t(r.left_samples()));
  EXPECT_FALSE(r.markers.empty());
  // Filled samples stay near the marker's neighbouring observed positions (no overshoot to 0).
  const Motion raw = load(kC3d);
  for (const MarkerGaps& g : r.markers)
    for (int f = 0; f < m.frames; ++f) {
      if (raw.is_valid(f, g.point) || !m.is_valid(f, g.point)) continue;
      ASSERT_GT(std::hypot(m.at(f, g.point)[0], m.at(f, g.point)[1], m.at(f, g.point)[2]), 1.0)
          << g.name << " frame " << f;
    }
}

TEST(PreprocessRealDataTest, PcaKeepsTheAskedVarianceOfCanonicalPoses) {
  CHOREO_REQUIRE_SHARED_DATA();
  std::vector<Motion> takes;
  for (const char* f : {kDance, "bandai-namco-1/dataset-1_walk_happy_001.bvh",
                        "bandai-namco-1/dataset-1_kick_normal_001.bvh"})
    takes.push_back(load(f));
  PipelineOptions o;
  o.remove_orientation = true;
  const PipelineState st = fit_pipeline(takes, o);
  std::vector<float> rows;
  int n = 0;
  for (const Motion& t : takes) {
    const Prepared p = apply_pipeline(st, t);
    rows.insert(rows.end(), p.data.begin(), p.data.end());
    n += p.frames;
  }
  const int dims = st.points * 3;
  const Pca pca = fit_pca(rows.data(), n, dims, 0.95);
  EXPECT_GE(pca.explained, 0.95);
  EXPECT_LT(pca.components, dims / 2);
  for (int k = 1; k < pca.components; ++k) {
    ASSERT_GE(pca.variances[k - 1], pca.variances[k]);
  }
  // The kept variance, measured on the codes, is what `explained` says.
  const std::vector<float> codes = pca.transform(rows.data(), n);
  const std::vector<float> recon = pca.inverse(codes.data(), n);
  double total = 0, residual = 0;
  for (int d = 0; d < dims; ++d)
    for (int r = 0; r < n; ++r) {
      total += std::pow(rows[size_t(r) * dims + d] - pca.mean[d], 2);
      residual += std::pow(rows[size_t(r) * dims + d] - recon[size_t(r) * dims + d], 2);
    }
  EXPECT_NEAR(1 - residual / total, pca.explained, 1e-3);
  const Pca full = fit_pca(rows.data(), n, dims, 1.0);
  const std::vector<float> full_codes = full.transform(rows.data(), n);
  EXPECT_LT(test::max_abs_diff(full.inverse(full_codes.data(), n), rows), 1e-4);
  std::printf("PCA on %d canonical frames: %d of %d components keep %.4f of the variance\n", n,
              pca.components, dims, pca.explained);
}

TEST(PreprocessRealDataTest, ThePapersSliceCannotRemoveOrientationButRoundTrips) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion m = load("mariel/mariel_selected_15x2000.json");
  PipelineOptions o;
  expect_round_trip(m, o);
  o.remove_orientation = true;
  try {
    fit_pipeline({m}, o);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no left/right points found"), std::string::npos);
  }
}

TEST(PreprocessRealDataTest, WindowsOfARealTakeRespectTheSplit) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion m = load(kDance);
  const WindowSplit s = split_windows({m.frames}, 10 + 1, 1, 0.2);
  const int split = split_frame(m.frames, 0.2);
  EXPECT_EQ(int(s.train.size()), split - 10);
  EXPECT_EQ(int(s.validation.size()), m.frames - split - 10);
}

}  // namespace
}  // namespace choreo

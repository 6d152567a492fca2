// Sequence-VAE variations and samples, and the pose-AE latent space, on tiny trained models.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "eval/motion_metrics.h"
#include "generate/latent_paths.h"
#include "generate/phrase_chain.h"
#include "generate/vae_vary.h"
#include "generate_test_models.h"
#include "models/model.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo {
namespace {

class VaeVary : public ::testing::Test {
 protected:
  void SetUp() override {
    CHOREO_REQUIRE_SHARED_DATA();
    path = test::tiny_model(Family::SeqVae);
  }
  std::string path;
};

TEST_F(VaeVary, SigmaZeroIsTheDecodersReconstruction) {
  const Model vae = Model::load(path, "cpu");
  const Motion take = read_motion(test::mariel_file());
  const int l = vae.seq_len();
  VaryOptions o;
  o.sigma = 0.0f;
  o.count = 2;
  o.keep_body = false;  // the decoder's own output, as decode_phrase gives it
  auto v = vary_phrase(vae, take, 200, 0, o);
  ASSERT_EQ(v.size(), 2u);
  ASSERT_EQ(v[0].frames, l);
  // By hand: encode the canonical phrase, decode μ, put back with the phrase's own transforms.
  Prepared p = apply_pipeline(vae.pipeline(), take.slice(200, 200 + l));
  std::vector<float> mu;
  vae.encode_phrase(p.data.data(), &mu, nullptr);
  std::vector<float> dec = vae.decode_phrase(mu.data());
  Motion want = invert_pipeline(vae.pipeline(), dec.data(), l, &p.transforms, vae.like());
  for (size_t i = 0; i < want.positions.size(); ++i) {
    ASSERT_NEAR(v[0].positions[i], want.positions[i], 1e-4);
    ASSERT_NEAR(v[1].positions[i], want.positions[i], 1e-4);
  }
}

TEST_F(VaeVary, DistanceToTheSourceGrowsWithSigma) {
  const Model vae = Model::load(path, "cpu");
  const Motion take = read_motion(test::mariel_file());
  double prev = -1;
  for (float s : {0.0f, 1.0f, 4.0f, 16.0f}) {
    VaryOptions o;
    o.sigma = s;
    o.count = 4;
    o.seed = 3;
    double d = 0;
    for (const Motion& m : vary_phrase(vae, take, 300, 0, o)) d += distance_to_source(m, take, 300);
    EXPECT_GT(d, prev) << "sigma " << s;
    prev = d;
  }
}

TEST_F(VaeVary, AnInputAtAnotherFrameRateIsAClearError) {
  const Model vae = Model::load(path, "cpu");
  Motion faster = read_motion(test::mariel_file());
  faster.fps = 140;  // the model dances at the paper's 35
  EXPECT_EQ(test::error_of([&] { vary_phrase(vae, faster, 300, 0, VaryOptions{}); }),
            "the input is at 140 fps, the model dances at 35 fps: resample it first (choreo convert "
            "IN OUT --fps 35)");
}

TEST_F(VaeVary, AnEncodingVariesAgainLikeAFreshVariation) {
  // What the studio's σ slider does: encode a (multi-window) phrase once, vary it at each σ.
  const Model vae = Model::load(path, "cpu");
  const Motion take = read_motion(test::mariel_file());
  const int frames = 2 * vae.seq_len() + 3;
  const PhraseEncoding e = encode_phrase(vae, take, 150, frames);
  EXPECT_EQ(e.window_starts.size(), e.means.size());
  EXPECT_GE(e.means.size(), 3u);
  for (float sigma : {0.0f, 0.5f, 2.0f}) {
    VaryOptions o;
    o.sigma = sigma;
    o.count = 2;
    o.seed = 11;
    const auto fresh = vary_phrase(vae, take, 150, frames, o);
    const auto again = vary_encoded(vae, e, o);
    ASSERT_EQ(again.size(), fresh.size());
    for (size_t k = 0; k < fresh.size(); ++k)
      EXPECT_EQ(again[k].positions, fresh[k].positions) << "sigma " << sigma << ", take " << k;
  }
}

TEST_F(VaeVary, LongInputsAreOneContinuousTake) {
  const Model vae = Model::load(path, "cpu");
  const Motion take = read_motion(test::mariel_file());
  VaryOptions o;
  o.sigma = 0.5f;
  auto v = vary_phrase(vae, take, 100, 3 * vae.seq_len() + 5, o);
  ASSERT_EQ(v[0].frames, 3 * vae.seq_len() + 5);
  // No jump at the window seams larger than the largest frame-to-frame step of the source.
  double worst_src = 0, worst = 0;
  for (int f = 1; f < v[0].frames; ++f) {
    worst_src = std::max(worst_src, distance_to_source(take.slice(100 + f, 101 + f), take, 99 + f));
    worst = std::max(worst, distance_to_source(v[0].slice(f, f + 1), v[0], f - 1));
  }
  EXPECT_LT(worst, 3 * worst_src + 0.05);
}

TEST_F(VaeVary, SamplesAndErrors) {
  const Model vae = Model::load(path, "cpu");
  auto s = sample_phrases(vae, 3, 1.0f, 9);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].frames, vae.seq_len());
  EXPECT_NE(s[0].positions, s[1].positions);
  // Phrase k of a batch is the phrase a single run with seed + k makes (up to the rounding of a
  // batched GEMM against a GEMV).
  const Motion alone = sample_phrases(vae, 1, 1.0f, 10)[0];
  for (size_t i = 0; i < alone.positions.size(); ++i) ASSERT_NEAR(alone.positions[i], s[1].positions[i], 1e-4);
  try {
    sample_phrases(vae, 1, -0.5f, 0);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "sigma must be in [0, 100], got -0.5");
  }
  const Motion take = read_motion(test::mariel_file());
  try {
    vary_phrase(vae, take, 1990, 0, {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "the input is too short: frames [1990, 2006) are asked for, it has 2000 frames");
  }
}

TEST_F(VaeVary, ChainedSamplesAreAsLongAsAskedAndKeepTheBody) {
  const Model vae = Model::load(path, "cpu");
  ChainOptions o;
  o.frames = 100;  // the tiny model's phrases are 16 frames: 7 phrases, 6 generated seams
  o.count = 2;
  o.seed = 3;
  const std::vector<Motion> takes = sample_chained(vae, o);
  ASSERT_EQ(takes.size(), 2u);
  for (const Motion& t : takes) {
    EXPECT_EQ(t.frames, 100);
    EXPECT_EQ(t.names, vae.like().names);
    EXPECT_EQ(t.edges.size(), vae.like().edges.size());
  }
  EXPECT_NE(takes[0].positions, takes[1].positions);
  // The seams flow: no frame-to-frame step at a seam's edges is far beyond the phrases' own.
  const Motion& t = takes[0];
  auto step = [&](int f) {
    double s = 0;
    for (int p = 0; p < t.points; ++p) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += std::pow(t.at(f + 1, p)[k] - t.at(f, p)[k], 2);
      s += std::sqrt(d) / t.points;
    }
    return s;
  };
  std::vector<double> steps;
  for (int f = 0; f + 1 < t.frames; ++f) steps.push_back(step(f));
  std::vector<double> sorted = steps;
  std::sort(sorted.begin(), sorted.end());
  const double p95 = sorted[size_t(0.95 * (sorted.size() - 1))];
  EXPECT_LE(*std::max_element(steps.begin(), steps.end()), 3.0 * p95);
  // One phrase or less: a phrase, cut.
  o.frames = 10;
  EXPECT_EQ(sample_chained(vae, o)[0].frames, 10);
  o.frames = 0;
  EXPECT_EQ(test::error_of([&] { sample_chained(vae, o); }), "--frames must be 1 to 126000 (an hour at the model's 35 fps), got 0");
}

class PoseLatent : public ::testing::Test {
 protected:
  void SetUp() override {
    CHOREO_REQUIRE_SHARED_DATA();
    path = test::tiny_model(Family::PoseAe);
  }
  std::string path;
};

TEST_F(PoseLatent, DecodedTrajectoryReproducesTheTakeWithinTheAeError) {
  const Model ae = Model::load(path, "cpu");
  const Motion take = read_motion(test::mariel_file()).slice(0, 200);
  LatentTrajectory t = encode_trajectory(ae, take);
  ASSERT_EQ(t.frames, 200);
  ASSERT_EQ(int(t.codes.size()), 200 * ae.latent());
  // The AE's own reconstruction error, frame by frame.
  Motion recon = decode_trajectory(ae, t.codes, t.frames, &t.transforms);
  const double ae_error = distance_to_source(recon, take, 0);
  // The same path, written out as points and read back through Catmull-Rom at one point per
  // frame, decodes to the same take.
  std::vector<float> path = resample_path(t.codes, t.frames, t.latent, t.frames);
  for (size_t i = 0; i < path.size(); ++i) ASSERT_NEAR(path[i], t.codes[i], 1e-5);
  Motion back = decode_trajectory(ae, path, t.frames, &t.transforms);
  EXPECT_LE(distance_to_source(back, take, 0), ae_error + 1e-4);
  // The AE learned something: far better than a frozen mean pose.
  Motion frozen = take;
  for (int f = 1; f < frozen.frames; ++f) std::copy_n(take.at(0, 0), take.points * 3, frozen.at(f, 0));
  EXPECT_LT(ae_error, distance_to_source(frozen, take, 0));
  // Going through the 2-D plane keeps the length and the model's shape.
  auto lifted = lift_from_plane(t.plane, t.projected, t.frames);
  EXPECT_EQ(decode_trajectory(ae, lifted, t.frames, nullptr).points, take.points);
}

TEST_F(PoseLatent, PerturbationWithZeroAmplitudeIsTheIdentity) {
  const Model ae = Model::load(path, "cpu");
  const Motion take = read_motion(test::mariel_file()).slice(0, 100);
  LatentTrajectory t = encode_trajectory(ae, take);
  Perturbation p;
  p.amplitude = 0.0f;
  p.frequency = 2.0f;
  EXPECT_EQ(perturb_trajectory(t.codes, t.frames, t.latent, p, 35.0f), t.codes);
  p.amplitude = 0.5f;
  p.dims = {1};
  auto wavy = perturb_trajectory(t.codes, t.frames, t.latent, p, 35.0f);
  double maxd = 0;
  for (int r = 0; r < t.frames; ++r)
    for (int d = 0; d < t.latent; ++d) {
      const double diff = std::abs(wavy[size_t(r) * t.latent + d] - t.codes[size_t(r) * t.latent + d]);
      if (d != 1) {
        ASSERT_EQ(diff, 0.0);
      }
      maxd = std::max(maxd, diff);
    }
  EXPECT_NEAR(maxd, 0.5, 0.01);
  p.dims = {t.latent};
  EXPECT_THROW(perturb_trajectory(t.codes, t.frames, t.latent, p, 35.0f), Error);
}

TEST_F(PoseLatent, ADrawnPathDecodesTheSameInThePlaneAsLiftedFirst) {
  const Model ae = Model::load(path, "cpu");
  const Motion a = read_motion(test::mariel_file()).slice(0, 60);
  const Motion b = read_motion(test::mariel_file()).slice(300, 340);
  const LatentMap map = fit_latent_map(ae, {&a, &b});
  ASSERT_EQ(map.rows, 100);
  ASSERT_EQ(int(map.points.size()), 200);
  float extent = 0;
  for (float v : map.points) extent = std::max(extent, std::abs(v));
  EXPECT_NEAR(extent, 0.95f, 1e-5);  // the farthest pose at the drawing surface's edge
  EXPECT_EQ(map.times.front(), 0.0f);
  EXPECT_EQ(map.times[59], 1.0f);  // each take's own 0 .. 1
  EXPECT_EQ(map.times[60], 0.0f);
  // Four points drawn in the plane: resampled there and lifted (the studio's order before) or
  // lifted and resampled in latent space (the CLI's) is one curve, decoded to one dance.
  const std::vector<float> drawn = {-0.5f, 0.1f, 0.2f, 0.6f, 0.7f, -0.3f, 0.1f, -0.8f};
  std::vector<float> in_plane(drawn.size());
  for (size_t i = 0; i < drawn.size(); ++i) in_plane[i] = drawn[i] / map.scale;
  const Motion dance = decode_drawn_path(ae, in_plane, 4, 2, 50, &map.plane);
  ASSERT_EQ(dance.frames, 50);
  const std::vector<float> lifted = lift_from_plane(map.plane, in_plane, 4);
  const Motion same = decode_drawn_path(ae, lifted, 4, ae.latent(), 50, nullptr);
  EXPECT_LT(distance_to_source(dance, same, 0), 1e-3);
  // What does not fit names what was expected.
  try {
    decode_drawn_path(ae, lifted, 4, ae.latent(), 50, &map.plane);
    FAIL() << "latent-size points accepted as plane points";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), fmt::format("path points have {} values, expected 2 (points in the "
                                       "plane)", ae.latent()).c_str());
  }
  EXPECT_THROW(decode_drawn_path(ae, in_plane, 4, 2, 50, nullptr), Error);
  EXPECT_THROW(fit_latent_map(ae, {}), Error);
}

TEST(LatentPaths, CatmullRomPassesThroughItsPointsAndInterpolates) {
  const std::vector<float> pts = {0, 0, 1, 2, 3, 1};  // 3 points in 2-D
  auto out = resample_path(pts, 3, 2, 5);             // s = 0, 0.5, 1, 1.5, 2
  EXPECT_FLOAT_EQ(out[0], 0);
  EXPECT_FLOAT_EQ(out[4], 1);
  EXPECT_FLOAT_EQ(out[5], 2);
  EXPECT_FLOAT_EQ(out[8], 3);
  EXPECT_FLOAT_EQ(out[9], 1);
  EXPECT_GT(out[2], 0);
  EXPECT_LT(out[2], 1);
  auto line = interpolate_codes({0, 0}, {1, 2}, 2, 3);
  EXPECT_EQ(line, (std::vector<float>{0, 0, 0.5f, 1, 1, 2}));
}

}  // namespace
}  // namespace choreo

// The v2 recipe (docs/models.md, "What makes it dance"): generation keeps the dancer's body, the
// ELBO VAE answers σ, the thread policy, and v1 model files still loading. Tiny models.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <fmt/format.h>
#include <map>
#include <nlohmann/json.hpp>

#include "eval/motion_metrics.h"
#include "generate/rnn_generate.h"
#include "train/families/family_training.h"
#include "generate/sigma_fit.h"
#include "generate/vae_vary.h"
#include "generate_test_models.h"
#include "models/lstm_mdn.h"
#include "models/seq_vae.h"
#include "models/model.h"
#include "models/model_file.h"
#include "models/network.h"
#include "motion/error.h"
#include "motion/io.h"
#include "train/losses.h"
#include "train/thread_policy.h"
#include "train/trainer.h"
#include "test_support.h"

namespace choreo {
namespace {

// What a call throws as choreo::Error, or "(no error)".
using test::error_of;

// ---- the thread policy: a pure function of sizes and the machine ----

// A VAE 4x the paper's width and batch: 2 * 128 * 4*1024 * 1024 = 1074 MFLOP per timestep.
ModelOptions big_vae() {
  ModelOptions o = preset_options(Family::SeqVae, "paper");
  o.seq_vae.hidden = 1024;
  o.seq_vae.batch = 128;
  return o;
}

TEST(ThreadPolicy, OneThreadForSmallProductsAllIdleCoresForBigOnes) {
  const ThreadMachine eight{8, 0};
  // Small products: the pose AEs (2 * 128 * 128*128 = 4.2 MFLOP at the quick sizes).
  for (const char* preset : {"paper", "quick"}) {
    const ModelOptions ae = preset_options(Family::PoseAe, preset);
    EXPECT_LT(largest_step_gemm_mflop(ae, 66), kSplitBlasGemmMflop) << preset;
    EXPECT_EQ(choose_threads(ae, 66, eight, false).threads, 1) << preset;
  }
  EXPECT_NEAR(largest_step_gemm_mflop(preset_options(Family::PoseAe, "quick"), 66), 4.19, 0.01);
  // The quick RNN (2 * 64 * 4*128 * 128 = 8.4 MFLOP per timestep), the paper's RNN (134.2) and,
  // without bf16, the paper's VAE (2 * 32 * 4*384 * 384 = 37.7): every idle core, in OpenBLAS's
  // pool.
  const ModelOptions rnn = preset_options(Family::Rnn, "quick");
  EXPECT_NEAR(largest_step_gemm_mflop(rnn, 66), 8.39, 0.01);
  EXPECT_EQ(choose_threads(rnn, 66, eight, false).threads, 8);
  const ThreadChoice paper_rnn = choose_threads(preset_options(Family::Rnn, "paper"), 66, eight, false);
  EXPECT_NEAR(paper_rnn.gemm_mflop, 134.2, 0.1);
  EXPECT_EQ(paper_rnn.threads, 8);
  EXPECT_EQ(paper_rnn.pool, ComputePool::Blas);
  const ModelOptions vae = preset_options(Family::SeqVae, "paper");
  EXPECT_NEAR(largest_step_gemm_mflop(vae, 66), 37.75, 0.01);
  const ThreadChoice c = choose_threads(vae, 66, eight, false);
  EXPECT_EQ(c.threads, 8);
  EXPECT_EQ(c.pool, ComputePool::Blas);
  EXPECT_NE(c.reason.find("37.7 MFLOP: 8 of 8 cores (0 busy) in OpenBLAS's pool"), std::string::npos)
      << c.reason;
  EXPECT_EQ(choose_threads(big_vae(), 66, ThreadMachine{1, 0}, false).threads, 1);
}

// Its bf16 products run in oneDNN on torch's pool: there the paper's VAE splits over torch's
// threads, with --no-bf16 over OpenBLAS's.
TEST(ThreadPolicy, APaperVaeInBf16UsesTheIdleCores) {
  const ThreadMachine bf16_cpu{8, 2, /*bf16_matmul=*/true};
  ModelOptions vae = preset_options(Family::SeqVae, "paper");
  const ThreadChoice c = choose_threads(vae, 66, bf16_cpu, false);
  EXPECT_EQ(c.threads, 6);
  EXPECT_NE(c.reason.find("(bf16)"), std::string::npos) << c.reason;
  EXPECT_EQ(choose_threads(vae, 66, bf16_cpu, /*serving=*/true).threads, 5);
  EXPECT_EQ(c.pool, ComputePool::Torch);
  // In fp32 the same products go to OpenBLAS: its pool gets the threads instead.
  vae.seq_vae.bf16 = false;
  EXPECT_EQ(choose_threads(vae, 66, bf16_cpu, false).pool, ComputePool::Blas);
  EXPECT_EQ(compute_pool(preset_options(Family::SeqVae, "paper"), /*bf16_matmul=*/false),
            ComputePool::Blas);
  // The counts each pool is handed: the chosen one gets the threads, the other one.
  EXPECT_EQ(c.torch_threads(), 6);
  EXPECT_EQ(c.blas_threads(), 1);
  const ThreadChoice fp32 = choose_threads(vae, 66, bf16_cpu, false);
  EXPECT_EQ(fp32.torch_threads(), 1);
  EXPECT_EQ(fp32.blas_threads(), 6);
  // The conv VAE multiplies in fp32 whatever the CPU, in oneDNN on torch's pool: its own size
  // decides (the next test).
  const ThreadChoice conv = choose_threads(preset_options(Family::SeqVae, "quick"), 66, bf16_cpu, false);
  EXPECT_EQ(conv.reason.find("(bf16)"), std::string::npos) << conv.reason;
  EXPECT_EQ(conv.pool, ComputePool::Torch);
}

// A conv VAE's widest product is a width-5 convolution over the whole batch: the quick one's
// 2 * (32 * 32) * 256 * 5*256 = 671 MFLOP splits, at 128 channels (168 MFLOP) it does not.
TEST(ThreadPolicy, AConvVaeSplitsByItsWidestConvolution) {
  const ThreadMachine eight{8, 0};
  ModelOptions vae = preset_options(Family::SeqVae, "quick");
  EXPECT_NEAR(largest_step_gemm_mflop(vae, 66), 671.1, 0.1);
  EXPECT_EQ(choose_threads(vae, 66, eight, false).threads, 8);
  vae.seq_vae.hidden = 128;
  EXPECT_NEAR(largest_step_gemm_mflop(vae, 66), 167.8, 0.1);
  EXPECT_EQ(choose_threads(vae, 66, eight, false).threads, 1);
}

TEST(ThreadPolicy, BusyCoresAndTheStudioAreLeftAlone) {
  const ModelOptions vae = big_vae();
  EXPECT_EQ(choose_threads(vae, 66, ThreadMachine{8, 3}, false).threads, 5);
  EXPECT_EQ(choose_threads(vae, 66, ThreadMachine{8, 3}, /*serving=*/true).threads, 4);
  EXPECT_EQ(choose_threads(vae, 66, ThreadMachine{2, 2}, false).threads, 1);  // never 0
  EXPECT_EQ(choose_threads(vae, 66, ThreadMachine{2, 0}, true).threads, 1);
  const ThreadMachine here = current_machine();
  EXPECT_GE(here.cores, 1);
  EXPECT_GE(here.busy_cores, 0);
  EXPECT_LE(here.busy_cores, here.cores);
}

TEST(ThreadPolicy, NegativeThreadsIsAClearError) {
  TrainRequest req;
  req.options = preset_options(Family::PoseAe, "quick");
  req.data = {"unused.bvh"};
  req.out = test::scratch_dir("threads") + "/m.choreo";
  req.threads = -2;
  const std::string error = error_of([&] { train_model(req); });
  EXPECT_NE(error.find("threads must be >= 1"), std::string::npos) << error;
}

// ---- generation keeps the body ----

// The quick preset at tiny sizes, on the first 400 frames of a Bandai-Namco take written to dir.
TrainRequest tiny_bvh_request(Family family, const std::string& dir) {
  const Motion take =
      read_motion(test::shared_file("bandai-namco-1/dataset-1_dance-short_normal_001.bvh"));
  write_motion(dir + "/slice.json", take.slice(0, 400));
  TrainRequest req;
  req.options = preset_options(family, "quick");
  req.options.rnn.hidden = 32;
  req.options.rnn.batch = 8;
  req.options.rnn.chunk = 32;
  req.options.seq_vae.seq_len = 16;
  req.options.seq_vae.layers = 1;
  req.options.seq_vae.hidden = 32;
  req.options.seq_vae.dense = 32;
  req.options.seq_vae.latent = 8;
  req.options.seq_vae.batch = 8;
  req.options.common.steps = 30;
  req.options.common.checkpoint_every = 1000;
  req.options.common.max_val_windows = 16;
  req.data = {dir + "/slice.json"};
  req.out = dir + "/model.choreo";
  req.threads = 1;
  req.write_metrics = false;
  req.device = "cpu";
  req.sampling_fit = test::short_sampling_fit();
  return req;
}

// A tiny RNN and VAE on the first 400 frames of a Bandai-Namco take (a BVH: rigid bones).
// `travels`: the RNN's opt-in residual, travelling recipe.
std::string tiny_bvh_model(Family family, bool travels = false) {
  static std::map<std::pair<Family, bool>, std::string> cache;
  if (cache.count({family, travels})) return cache[{family, travels}];
  TrainRequest req = tiny_bvh_request(
      family, test::scratch_dir(std::string("body-") + to_string(family) + (travels ? "-travel" : "")));
  req.options.rnn.residual = req.options.rnn.travel = travels;
  if (travels) req.options.rnn.pca = 0;  // windows shift in point coordinates only
  if (travels) req.options.rnn.travel_velocity = false;  // its frames travel already
  train_model(req);
  return cache[{family, travels}] = req.out;
}

// Largest std/mean over the skeleton's bones (but the one from the static joint_Root).
double worst_bone_spread(const Motion& m) {
  double worst = 0;
  const auto& parents = m.skeleton->parents;
  for (int j = 2; j < m.points; ++j) {
    if (parents[j] < 1) continue;
    double sum = 0, sq = 0;
    for (int f = 0; f < m.frames; ++f) {
      double d2 = 0;
      for (int k = 0; k < 3; ++k) d2 += std::pow(m.at(f, j)[k] - m.at(f, parents[j])[k], 2);
      sum += std::sqrt(d2), sq += d2;
    }
    const double mean = sum / m.frames;
    worst = std::max(worst, std::sqrt(std::max(0.0, sq / m.frames - mean * mean)) / mean);
  }
  return worst;
}

TEST(KeepBody, RnnOutputKeepsEveryBoneLengthAndTheRawOutputDoesNot) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Model model = Model::load(tiny_bvh_model(Family::Rnn), "cpu");
  ASSERT_FALSE(model.body().empty());
  EXPECT_EQ(model.recipe(), "v2");
  RnnGenerateOptions o;
  o.frames = 60;
  o.count = 2;
  o.seed = 4;
  const RnnGenerated kept = generate_rnn(model, nullptr, 0, o);  // from the stored seed frames
  EXPECT_EQ(kept.context, "seed_frames");
  ASSERT_TRUE(kept.takes[0].skeleton.has_value());
  for (const Motion& m : kept.takes) EXPECT_LT(worst_bone_spread(m), 1e-4);
  o.keep_body = false;
  const RnnGenerated raw = generate_rnn(model, nullptr, 0, o);
  EXPECT_GT(worst_bone_spread(raw.takes[0]), 1e-3);  // 30 steps: the network alone stretches
}

// Largest angle (radians) by which a joint of the take lies outside the model's ranges. The
// takes are in the room, the ranges canonical: angles do not change between the two.
double worst_joint_error(const BodyModel& body, const Motion& m) {
  double worst = 0;
  for (int f = 0; f < m.frames; ++f) worst = std::max(worst, body_joint_error(body, m.at(f, 0)));
  return worst;
}

double worst_star_error(const BodyModel& body, const Motion& m) {
  double worst = 0;
  for (int f = 0; f < m.frames; ++f) worst = std::max(worst, body_star_error(body, m.at(f, 0)));
  return worst;
}

TEST(KeepBody, RnnOutputKeepsTheJointsOfTheTrainingTakesAndFreeJointsKeepsOnlyTheLengths) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Model model = Model::load(tiny_bvh_model(Family::Rnn), "cpu");
  ASSERT_EQ(model.body().stars.size(), 2u);  // the hips and the chest
  ASSERT_EQ(model.body().bends.size(), model.body().bones.size());
  EXPECT_NE(describe_model(read_model_info(tiny_bvh_model(Family::Rnn))).find("20 bend ranges, 2 rigid stars"),
            std::string::npos);
  RnnGenerateOptions o;
  o.frames = 60;
  o.count = 2;
  o.seed = 4;
  for (const Motion& m : generate_rnn(model, nullptr, 0, o).takes) {
    EXPECT_LT(worst_joint_error(model.body(), m), 1e-3);
    EXPECT_LT(worst_star_error(model.body(), m), 1e-3);  // float rounding of the stored star
    EXPECT_LT(worst_bone_spread(m), 1e-4);  // the lengths still hold
  }
  o.keep_joints = false;
  const Motion free = generate_rnn(model, nullptr, 0, o).takes[0];
  EXPECT_GT(worst_joint_error(model.body(), free), 0.1);
  EXPECT_GT(worst_star_error(model.body(), free), 0.1);
  EXPECT_LT(worst_bone_spread(free), 1e-4);
}

// ---- the RNN's own σ scale ----

TEST(SigmaFit, TheTrainerStoresTheScaleItsTakesMoveAtAndGenerationUsesItUnlessTold) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string path = tiny_bvh_model(Family::Rnn);
  const Model model = Model::load(path, "cpu");
  ASSERT_TRUE(model.fitted_sigma_scale().has_value());
  const float fitted = *model.fitted_sigma_scale();
  EXPECT_GE(fitted, 0.1f);
  EXPECT_LE(fitted, 1.5f);
  const ModelFile file = read_model_file(path);
  ASSERT_TRUE(file.meta.contains("sampling"));
  const double ratio = file.meta["sampling"]["speed_ratio"].get<double>();
  // The bisection lands near the target unless the scale hit an end of its range.
  // The bisection lands on its target, or at an end of its range that cannot reach it (this
  // tiny model moves too fast even at the smallest scale).
  EXPECT_TRUE(std::abs(ratio - kSigmaFitSpeed) < 0.1 || (fitted < 0.11f && ratio > kSigmaFitSpeed) ||
              (fitted > 1.49f && ratio < kSigmaFitSpeed))
      << fitted << " " << ratio;
  EXPECT_NE(describe_model(read_model_info(path)).find("sampling:    σ scale"), std::string::npos);
  // The noise time is fitted with it, one of the times tried, and stored with its jerk.
  ASSERT_TRUE(model.fitted_noise_seconds().has_value());
  const float noise = *model.fitted_noise_seconds();
  const std::vector<float> tried = test::short_sampling_fit().noise_times;
  EXPECT_NE(std::find(tried.begin(), tried.end(), noise), tried.end()) << noise;
  EXPECT_GT(file.meta["sampling"]["jerk_ratio"].get<double>(), 0.0);
  EXPECT_NE(describe_model(read_model_info(path)).find(fmt::format("noise {:.3f} s", noise)),
            std::string::npos);
  RnnGenerateOptions o;
  o.frames = 20;
  EXPECT_FLOAT_EQ(generate_rnn(model, nullptr, 0, o).sigma_scale, fitted);
  EXPECT_FLOAT_EQ(generate_rnn(model, nullptr, 0, o).noise_seconds, noise);
  o.sigma_scale = 0.3f;
  o.noise_seconds = 0.6f;
  EXPECT_FLOAT_EQ(generate_rnn(model, nullptr, 0, o).sigma_scale, 0.3f);
  EXPECT_FLOAT_EQ(generate_rnn(model, nullptr, 0, o).noise_seconds, 0.6f);
  // A larger scale moves the figure faster, what the bisection relies on; and a target between
  // the two ends' speeds is found inside the range.
  SigmaFitOptions few;
  few.seconds = 8;  // 240 frames at the tiny model's 30 fps
  few.settle_seconds = 2;
  const double dancer = 1.0;  // any unit: the ratios share it
  few.target = 1e9;           // never reached: the fit returns the high end's ratio
  few.low = 0.05f;
  few.high = 0.1f;
  const double slow = fit_sigma_scale(model, dancer, few).speed_ratio;
  few.low = 1.0f;
  few.high = 2.0f;
  const double fast = fit_sigma_scale(model, dancer, few).speed_ratio;
  EXPECT_GT(fast, 1.5 * slow);
  few.low = 0.1f;
  few.target = 0.5 * (slow + fast);
  const SigmaFit mid = fit_sigma_scale(model, dancer, few);
  EXPECT_GT(mid.sigma_scale, 0.11f);
  EXPECT_LT(mid.sigma_scale, 1.9f);
  EXPECT_NEAR(mid.speed_ratio, few.target, 0.2 * (fast - slow));
}

TEST(SigmaFit, TheNoiseTimeIsTheOneWhoseJerkIsTheDancersAndOldFilesKeepTheDefault) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string path = tiny_bvh_model(Family::Rnn);
  const Model model = Model::load(path, "cpu");
  SigmaFitOptions few;
  few.seconds = 8;  // 240 frames at the tiny model's 30 fps
  few.settle_seconds = 2;
  few.low = 1e-4f;  // wide enough that the tiny model reaches the speed at both times
  few.high = 30.0f;
  few.rounds = 12;
  const double step = 1.0;  // any unit: the ratios share it
  // 0.8 of what the largest scale moves at with 0.3 s noise: within reach at 0.3 s, and at
  // 0.05 s, which moves faster at any scale (even the smallest: the pick hops between the
  // untrained mixture's components; this model: 0.017 to 0.12 at 0.05 s, 0.005 to 0.031 at 0.3).
  SigmaFitOptions top = few;
  top.target = 1e9;
  top.noise_seconds = 0.3f;
  few.target = 0.8 * fit_sigma_scale(model, step, top).speed_ratio;
  // Long noise moves the figure more smoothly than short noise at the same speed: the premise.
  SigmaFitOptions at_rough = few, at_smooth = few, both = few;
  at_rough.noise_times = {0.05f};
  at_smooth.noise_times = {0.3f};
  both.noise_times = {0.05f, 0.3f};
  const SigmaFit rough = fit_sampling(model, step, 1.0, at_rough);
  const SigmaFit smooth = fit_sampling(model, step, 1.0, at_smooth);
  EXPECT_FLOAT_EQ(rough.noise_seconds, 0.05f);
  EXPECT_NEAR(rough.speed_ratio, few.target, 0.05 * few.target);
  EXPECT_NEAR(smooth.speed_ratio, few.target, 0.05 * few.target);
  EXPECT_GT(rough.jerk_ratio, 1.3 * smooth.jerk_ratio);
  // A dancer as jerky as each picks that one.
  EXPECT_FLOAT_EQ(fit_sampling(model, step, rough.jerk_ratio, both).noise_seconds, 0.05f);
  EXPECT_FLOAT_EQ(fit_sampling(model, step, smooth.jerk_ratio, both).noise_seconds, 0.3f);
  EXPECT_NE(error_of([&] { fit_sampling(model, step, 0.0, few); }).find("needs the dancer's jerk"),
            std::string::npos);

  // A file from before the noise time was fitted generates at the default; a bad one is an
  // error naming the file.
  ModelFile f = read_model_file(path);
  f.meta["sampling"].erase("noise_seconds");
  const std::string dir = test::scratch_dir("noise-time");
  write_model_file(dir + "/old.choreo", f);
  const Model old = Model::load(dir + "/old.choreo", "cpu");
  EXPECT_FALSE(old.fitted_noise_seconds().has_value());
  RnnGenerateOptions o;
  o.frames = 10;
  EXPECT_FLOAT_EQ(generate_rnn(old, nullptr, 0, o).noise_seconds, kDefaultNoiseSeconds);
  f.meta["sampling"]["noise_seconds"] = -1;
  write_model_file(dir + "/bad.choreo", f);
  const std::string error = error_of([&] { Model::load(dir + "/bad.choreo", "cpu"); });
  EXPECT_NE(error.find(dir + "/bad.choreo"), std::string::npos) << error;
  EXPECT_NE(error.find("\"noise_seconds\": 0..3600"), std::string::npos) << error;
}

TEST(SigmaFit, TheDancersStepSkipsTheJumpBetweenTakesAndBadInputIsClear) {
  // One point; take 1 at x = 0, 1, 3, take 2 at x = 10, 10.5: steps 1, 2, 0.5.
  const std::vector<float> frames = {0, 0, 0, 1, 0, 0, 3, 0, 0, 10, 0, 0, 10.5f, 0, 0};
  EXPECT_DOUBLE_EQ(mean_frame_step(frames.data(), {3, 2}, 3), 3.5 / 3);
  // ... and its jerk: x = t³ has a third difference of 6 everywhere, x = t² of 0; a take of
  // three frames has none, and the jump between takes is not one.
  std::vector<float> cubic;
  for (int t = 0; t < 5; ++t) cubic.insert(cubic.end(), {float(t * t * t), 0, 0});
  for (int t = 0; t < 5; ++t) cubic.insert(cubic.end(), {float(100 + t * t), 0, 0});
  for (int t = 0; t < 3; ++t) cubic.insert(cubic.end(), {float(-50 * t * t * t), 0, 0});
  EXPECT_DOUBLE_EQ(mean_frame_jerk(cubic.data(), {5, 5, 3}, 3), 6.0 * 2 / 4);
  CHOREO_REQUIRE_SHARED_DATA();
  const Model vae = Model::load(tiny_bvh_model(Family::SeqVae), "cpu");
  EXPECT_NE(error_of([&] { fit_sigma_scale(vae, 1.0); }).find("for rnn models, this is a seq-vae"),
            std::string::npos);
  const Model rnn = Model::load(tiny_bvh_model(Family::Rnn), "cpu");
  EXPECT_NE(error_of([&] { fit_sigma_scale(rnn, 0.0); }).find("mean step of 0"), std::string::npos);
}

TEST(KeepBody, VaeSamplesAndVariationsKeepEveryBoneLength) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Model vae = Model::load(tiny_bvh_model(Family::SeqVae), "cpu");
  ASSERT_FALSE(vae.body().empty());
  for (const Motion& m : sample_phrases(vae, 2, 1.0f, 5)) EXPECT_LT(worst_bone_spread(m), 1e-4);
  EXPECT_GT(worst_bone_spread(sample_phrases(vae, 1, 1.0f, 5, /*keep_body=*/false)[0]), 1e-3);
}

// ---- the ELBO VAE answers σ ----

TEST(VaeSigma, ThreeSigmaLiesFartherFromTheSourceThanHalfASigma) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Model vae = Model::load(test::tiny_model(Family::SeqVae), "cpu");
  EXPECT_EQ(vae.options().seq_vae.loss, "elbo");
  const Motion take = read_motion(test::mariel_file());
  auto distance = [&](float sigma) {
    VaryOptions o;
    o.sigma = sigma;
    o.count = 4;
    o.seed = 9;
    double d = 0;
    for (const Motion& m : vary_phrase(vae, take, 500, 0, o)) d += distance_to_source(m, take, 500);
    return d / 4;
  };
  const double half = distance(0.5f), three = distance(3.0f);
  EXPECT_GT(three, 1.5 * half) << "sigma 0.5: " << half << ", sigma 3: " << three;
}

// ---- augmentation: mirror images and time warps ----

TEST(Augment, AMirroredFrameSwapsLeftAndRightAndTwiceIsTheFrameItself) {
  LossSetup s;
  s.pipeline.up = UpAxis::Y;
  s.pipeline.shift = {0.1f, 0.0f, 0.0f};
  s.pipeline.scale = 2.0;
  enable_mirror(s, {0, 2, 1});  // a midline point, then a left and a right one
  torch::Tensor x = torch::tensor({0.0f, 1.0f, 0.0f, 0.3f, 0.5f, 0.2f, -0.4f, 0.6f, 0.1f}).view({1, 1, 9});
  torch::Tensor m = mirror_windows(x, s);
  // Canonical x = (room x - 0.1) * 2, so room x -> -room x is canonical x -> -x - 0.4.
  const std::vector<float> want = {-0.4f, 1.0f, 0.0f, 0.0f, 0.6f, 0.1f, -0.7f, 0.5f, 0.2f};
  for (int d = 0; d < 9; ++d) EXPECT_NEAR(m.view(-1)[d].item<float>(), want[d], 1e-6) << d;
  EXPECT_TRUE(torch::allclose(mirror_windows(m, s), x, 1e-5, 1e-6));
}

TEST(Augment, ReplayAtSpeedInterpolatesFromTheFirstFrame) {
  torch::Tensor ramp = torch::arange(9, torch::kFloat32).view({1, 9, 1}).repeat({3, 1, 2});  // (3, 9, 2)
  torch::Tensor out = replay_at_speed(ramp, 5, torch::tensor({1.0f, 0.5f, 2.0f}));           // (3, 5, 2)
  for (int t = 0; t < 5; ++t) {
    EXPECT_FLOAT_EQ(out[0][t][1].item<float>(), float(t));
    EXPECT_FLOAT_EQ(out[1][t][1].item<float>(), 0.5f * t);
    EXPECT_FLOAT_EQ(out[2][t][0].item<float>(), 2.0f * t);
  }
}

TEST(Augment, AVaeTrainedOnMirrorImagesAndTimeWarpsStillLearnsAndSaysSo) {
  CHOREO_REQUIRE_SHARED_DATA();
  TrainRequest req = tiny_bvh_request(Family::SeqVae, test::scratch_dir("augment-vae"));
  req.options.seq_vae.lr = 3e-3;
  req.options.seq_vae.time_warp = 1.5;
  req.options.common.mirror = true;
  req.options.common.steps = 60;
  std::vector<double> losses;
  std::string log;
  TrainCallbacks cb;
  cb.on_progress = [&](const TrainProgress& p) { losses.push_back(p.step_loss); };
  cb.on_log = [&](const std::string& line) { log += line + "\n"; };
  ASSERT_EQ(train_model(req, cb).status, TrainStatus::Finished);
  ASSERT_EQ(losses.size(), 60u);
  const double first = (losses[0] + losses[1] + losses[2]) / 3;
  const double last = (losses[57] + losses[58] + losses[59]) / 3;
  EXPECT_LT(last, first / 2) << "loss " << first << " -> " << last;
  EXPECT_NE(log.find("mirror: half the windows reflected left for right"), std::string::npos) << log;
  const Model m = Model::load(req.out, "cpu");
  EXPECT_TRUE(m.options().common.mirror);
  EXPECT_DOUBLE_EQ(m.options().seq_vae.time_warp, 1.5);
}

// ---- the RNN proposes motion, and travels ----

TEST(RnnResidual, MeansAreOffsetsFromTheFrameJustRead) {
  torch::NoGradGuard no_grad;
  LstmMdnOptions o;
  o.layers = 1;
  o.hidden = 8;
  o.mixtures = 2;
  o.predict = 2;
  torch::Tensor x = torch::randn({2, 3, 6});  // (B, T, D)
  for (bool residual : {true, false}) {
    o.residual = residual;
    LstmMdn net(/*dims=*/6, o);
    net->head->proj->weight.zero_();
    net->head->proj->bias.zero_();
    MdnParams p = net->forward(x);  // means (B, T, K, n*D): a zero head proposes "no change"
    torch::Tensor want = residual ? x.repeat({1, 1, 2}).unsqueeze(2).expand_as(p.means)
                                  : torch::zeros_like(p.means);
    EXPECT_TRUE(torch::allclose(p.means, want)) << "residual " << residual;
  }
}

TEST(RnnTravel, ATravellingRnnKeepsItsPlaceInTheRoomAndContinuesFromThePrompt) {
  CHOREO_REQUIRE_SHARED_DATA();
  EXPECT_FALSE(preset_options(Family::Rnn, "paper").rnn.travel);
  EXPECT_FALSE(preset_options(Family::Rnn, "quick").rnn.residual);
  EXPECT_TRUE(Model::load(tiny_bvh_model(Family::Rnn), "cpu").pipeline().options.center);
  // Only RNNs store where their frames may stand: nothing else feeds itself its own output.
  EXPECT_FALSE(Model::load(tiny_bvh_model(Family::Rnn), "cpu").meta().placement.empty());
  EXPECT_TRUE(Model::load(tiny_bvh_model(Family::SeqVae), "cpu").meta().placement.empty());
  const Model model = Model::load(tiny_bvh_model(Family::Rnn, /*travels=*/true), "cpu");
  EXPECT_TRUE(model.options().rnn.travel);
  EXPECT_FALSE(model.pipeline().options.center);  // frames keep where they stand
  // A prompt 5 m away from anywhere the model saw: the continuation starts where it ends.
  Motion prompt = read_motion(test::shared_file("bandai-namco-1/dataset-1_dance-short_normal_001.bvh"))
                      .slice(500, 540);
  for (int f = 0; f < prompt.frames; ++f)
    for (int p = 0; p < prompt.points; ++p) prompt.at(f, p)[0] += 500.0f;
  RnnGenerateOptions o;
  o.frames = 10;
  o.mean = true;  // the network's proposal, not a tiny model's wide σ
  const Motion made = generate_rnn(model, &prompt, 0, o).takes[0];
  const int hips = 1;
  double gap = 0;
  for (int k = 0; k < 3; ++k)
    gap += std::pow(made.at(0, hips)[k] - prompt.at(prompt.frames - 1, hips)[k], 2);
  EXPECT_LT(std::sqrt(gap), 50.0) << "cm between the prompt's last hips and the first generated";
}

// How far the mean of a take's points travels per frame, horizontally (Y up).
double centre_travel_per_frame(const Motion& m) {
  double path = 0, x0 = 0, z0 = 0;
  for (int f = 0; f < m.frames; ++f) {
    double x = 0, z = 0;
    for (int p = 0; p < m.points; ++p) x += m.at(f, p)[0], z += m.at(f, p)[2];
    x /= m.points, z /= m.points;
    if (f > 0) path += std::hypot(x - x0, z - z0);
    x0 = x, z0 = z;
  }
  return path / std::max(1, m.frames - 1);
}

TEST(RnnTravel, AnRnnThatProposesItsCentreStepsWalksAcrossTheFloorWhereTheCentredOneStaysPut) {
  CHOREO_REQUIRE_SHARED_DATA();
  ModelOptions clash = preset_options(Family::Rnn, "quick");
  EXPECT_EQ(travel_clash(clash), nullptr);
  clash.rnn.pca = 0.9;  // the trainer then trains without the travel, and says why
  EXPECT_STREQ(travel_clash(clash), "the steps ride beside point coordinates, not PCA codes");
  EXPECT_NO_THROW(validate(clash));
  EXPECT_TRUE(preset_options(Family::Rnn, "quick").rnn.travel_velocity);
  EXPECT_FALSE(preset_options(Family::Rnn, "paper").rnn.travel_velocity);
  const std::string path = tiny_bvh_model(Family::Rnn);
  const Model model = Model::load(path, "cpu");
  ASSERT_TRUE(model.meta().travels());
  EXPECT_GT(model.meta().travel_gain, 0.0f);
  EXPECT_EQ(model.meta().model_dims(), model.dims() + 2);
  EXPECT_EQ(model.meta().seed_steps.size(), size_t(model.meta().seed_rows) * 2);
  EXPECT_EQ(model.meta().travel_point, -1);  // the frames' centre
  EXPECT_NE(describe_model(read_model_info(path)).find("travels (the steps of the centre"), std::string::npos);

  // The training slice travels; the takes of the travelling model do too, at the dancer's pace
  // within a wide margin (a tiny model, 30 steps), the centred model's not at all.
  const Motion slice =  // what tiny_bvh_request trains on
      read_motion(test::shared_file("bandai-namco-1/dataset-1_dance-short_normal_001.bvh")).slice(0, 400);
  const double dancer = centre_travel_per_frame(slice);
  ASSERT_GT(dancer, 0.1) << "cm per frame of travel in the training slice";
  RnnGenerateOptions o;
  o.frames = 150;
  o.count = 2;
  o.seed = 3;
  const RnnGenerated walked = generate_rnn(model, nullptr, 0, o);
  TrainRequest centred = tiny_bvh_request(Family::Rnn, test::scratch_dir("body-rnn-centred"));
  centred.options.rnn.travel_velocity = false;
  train_model(centred);
  const RnnGenerated stayed = generate_rnn(Model::load(centred.out, "cpu"), nullptr, 0, o);
  for (int b = 0; b < 2; ++b) {
    EXPECT_GT(centre_travel_per_frame(walked.takes[b]), 0.2 * dancer) << "take " << b;
    EXPECT_LT(centre_travel_per_frame(walked.takes[b]), 5.0 * dancer) << "take " << b;
    EXPECT_LT(centre_travel_per_frame(stayed.takes[b]), 0.02 * dancer) << "take " << b;
  }

  // A prompt walks on from where it ends.
  const Motion prompt = slice.slice(300, 340);
  o.count = 1;
  const Motion made = generate_rnn(model, &prompt, prompt.frames - model.lookback(), o).takes[0];
  const double gap = std::hypot(made.at(0, 1)[0] - prompt.at(prompt.frames - 1, 1)[0],
                                made.at(0, 1)[2] - prompt.at(prompt.frames - 1, 1)[2]);
  EXPECT_LT(gap, 30.0) << "cm between the prompt's last hips and the first generated";

  // A travelling model's file without its gain names the file and what is missing.
  ModelFile f = read_model_file(path);
  f.meta.erase("travel");
  const std::string broken = test::scratch_dir("body-rnn-centred") + "/no-gain.choreo";
  write_model_file(broken, f);
  const std::string error = error_of([&] { Model::load(broken, "cpu"); });
  EXPECT_NE(error.find(broken), std::string::npos) << error;
  EXPECT_NE(error.find("a travelling RNN needs {\"point\""), std::string::npos) << error;
}

// ---- the conv sequence VAE ----

SeqVaeOptions tiny_conv_vae(int seq_len, int latent) {
  SeqVaeOptions o;
  o.arch = "conv";
  o.seq_len = seq_len;
  o.hidden = 16;
  o.dense = 12;
  o.latent = latent;
  return o;
}

// The quick preset's VAE at 16 frames, small enough to build in a test.
ModelOptions tiny_quick_vae(int hidden, int latent) {
  ModelOptions o = preset_options(Family::SeqVae, "quick");
  o.seq_vae.seq_len = 16;
  o.seq_vae.hidden = hidden;
  o.seq_vae.latent = latent;
  return o;
}

TEST(VaeArch, TheConvVaeEncodesAndDecodesWholePhrases) {
  SeqVae vae(/*dims=*/9, tiny_conv_vae(/*seq_len=*/24, /*latent=*/5));
  torch::Tensor x = torch::randn({3, 24, 9});  // (B, L, D)
  auto [mu, logvar] = vae->encode(x);
  EXPECT_EQ(mu.sizes(), (std::vector<int64_t>{3, 5}));
  EXPECT_EQ(logvar.sizes(), (std::vector<int64_t>{3, 5}));
  EXPECT_EQ(vae->decode(mu, 24).sizes(), (std::vector<int64_t>{3, 24, 9}));
  // Every frame of the phrase reaches z: the encoder reads all of it, not a last state.
  torch::Tensor first = x.clone();
  first.select(1, 0).add_(1.0);
  EXPECT_FALSE(torch::allclose(vae->encode(first).first, mu));
  EXPECT_THROW(vae->decode(mu, 16), c10::Error);  // the grid is the phrase length
  ModelOptions bad = preset_options(Family::SeqVae, "quick");
  bad.seq_vae.seq_len = 20;
  EXPECT_EQ(error_of([&] { validate(bad); }), "seq-len 20: the conv VAE needs a multiple of 8");
}

TEST(VaeArch, TheLatentGridKeepsEachEighthOfThePhraseInItsOwnChannelsAndTheQuickPresetUsesIt) {
  EXPECT_EQ(preset_options(Family::SeqVae, "quick").seq_vae.arch, "conv-grid");
  EXPECT_EQ(preset_options(Family::SeqVae, "paper").seq_vae.arch, "lstm");
  SeqVaeOptions o = tiny_conv_vae(/*seq_len=*/64, /*latent=*/16);  // 8 times x 2 channels
  o.arch = "conv-grid";
  SeqVae vae(/*dims=*/9, o);
  EXPECT_FALSE(vae->enc_dense);  // no layer reads the whole phrase
  torch::Tensor x = torch::randn({3, 64, 9});  // (B, L, D)
  auto [mu, logvar] = vae->encode(x);
  EXPECT_EQ(mu.sizes(), (std::vector<int64_t>{3, 16}));
  EXPECT_EQ(logvar.sizes(), (std::vector<int64_t>{3, 16}));
  const torch::Tensor y = vae->decode(mu, 64);
  ASSERT_EQ(y.sizes(), (std::vector<int64_t>{3, 64, 9}));
  // z is channel-major, (C, L/8) flattened: unit 0 is channel 0 at the first eighth. Moving it
  // moves the phrase's beginning and leaves its last 25 frames exactly as they were (the
  // decoder's receptive field from the first latent time ends at frame 38).
  torch::Tensor z = mu.clone();
  z.select(1, 0).add_(3.0);
  const torch::Tensor moved = (vae->decode(z, 64) - y).abs();
  EXPECT_GT(moved.narrow(1, 0, 8).max().item<double>(), 1e-4);
  EXPECT_EQ(moved.narrow(1, 39, 25).max().item<double>(), 0.0);
  EXPECT_GT(moved.narrow(1, 30, 9).max().item<double>(), 0.0);  // ... and reaches up to it
  ModelOptions bad = preset_options(Family::SeqVae, "quick");
  bad.seq_vae.arch = "conv-grid";
  bad.seq_vae.seq_len = 32;
  bad.seq_vae.latent = 30;
  EXPECT_EQ(error_of([&] { validate(bad); }),
            "latent 30: conv-grid splits the latent over seq-len / 8 = 4 times, so it needs a "
            "multiple of 4");
}

TEST(VaeArch, AFinerLatentGridPlacesEachUnitNearerItsMomentAndOldFilesKeepTheEighths) {
  // latent_every 4: 16 times x 1 channel over 64 frames. Moving the first time's unit moves
  // the phrase's beginning but leaves its second half exactly as it was; on the grid of eighths
  // (the test above) the same move reaches frame 38.
  SeqVaeOptions o = tiny_conv_vae(/*seq_len=*/64, /*latent=*/16);
  o.arch = "conv-grid";
  o.latent_every = 4;
  SeqVae vae(/*dims=*/9, o);
  torch::Tensor x = torch::randn({2, 64, 9});  // (B, L, D)
  auto [mu, logvar] = vae->encode(x);
  EXPECT_EQ(mu.sizes(), (std::vector<int64_t>{2, 16}));
  const torch::Tensor y = vae->decode(mu, 64);
  ASSERT_EQ(y.sizes(), (std::vector<int64_t>{2, 64, 9}));
  torch::Tensor z = mu.clone();
  z.select(1, 0).add_(3.0);
  const torch::Tensor moved = (vae->decode(z, 64) - y).abs();
  EXPECT_GT(moved.narrow(1, 0, 4).max().item<double>(), 1e-4);
  EXPECT_EQ(moved.narrow(1, 32, 32).max().item<double>(), 0.0);
  // The encoder keeps its depth: three layers after the first, one of them unstrided.
  EXPECT_EQ(vae->enc_conv->size(), 4u);
  EXPECT_EQ(vae->enc_conv[3]->as<torch::nn::Conv1d>()->options.stride()->front(), 1);

  // A model file without the setting was trained on eighths.
  nlohmann::json j = to_json(preset_options(Family::SeqVae, "quick"));
  EXPECT_EQ(j["seq_vae"]["latent_every"], 8);
  j["seq_vae"].erase("latent_every");
  j.erase("schema");
  EXPECT_EQ(model_options_from_json(j).seq_vae.latent_every, 8);
  ModelOptions bad = preset_options(Family::SeqVae, "quick");
  bad.seq_vae.latent_every = 3;
  EXPECT_EQ(error_of([&] { validate(bad); }), "latent-every 3: conv-grid takes 8, 4 or 2");
  bad.seq_vae.latent_every = 4;
  bad.seq_vae.latent = 60;
  EXPECT_EQ(error_of([&] { validate(bad); }),
            "latent 60: conv-grid splits the latent over seq-len / 4 = 8 times, so it needs a "
            "multiple of 8");
}

TEST(VaeLoss, TheDistanceReconstructionIsEachPointsDistanceOverTheDecodersScale) {
  // Validation loss = (reconstruction + KL) / L. Against the same network and phrases the two
  // reconstruction terms are sum d² / (2 s²) and sum d / s for the points' distances d.
  const ModelOptions o = tiny_quick_vae(/*hidden=*/8, /*latent=*/4);
  torch::manual_seed(5);
  Network net = build_network(o, /*dims=*/6);
  net.seq_vae->eval();
  LossSetup s;
  s.options = o;
  s.pipeline.unit = Unit::Millimetre;
  s.pipeline.scale = 0.01;  // canonical = mm / 100: recon_mm 15 is 0.15
  const torch::Tensor data = torch::randn({40, 6});
  const torch::Tensor starts = torch::tensor({0, 9, 20}, torch::kInt64);
  torch::NoGradGuard no_grad;
  const torch::Tensor x = gather_windows(data, starts, 16);
  auto [mu, logvar] = net.seq_vae->encode(x);
  const torch::Tensor d = (net.seq_vae->decode(mu, 16) - x).view({3, 16, 2, 3}).norm(2, 3);
  const double kl = (-0.5 * (1 + logvar - mu.square() - logvar.exp())).mean(0).sum().item<double>();
  const double sx = 0.15;
  const double gaussian = validation_loss(net, s, data, starts).item<double>();
  EXPECT_NEAR(gaussian, ((d.square().sum() / 3).item<double>() / (2 * sx * sx) + kl) / 16, 1e-3 * gaussian);
  s.options.seq_vae.recon = "distance";
  const double distance = validation_loss(net, s, data, starts).item<double>();
  EXPECT_NEAR(distance, ((d.sum() / 3).item<double>() / sx + kl) / 16, 1e-3 * distance);
  EXPECT_EQ(model_options_from_json(to_json(s.options)).seq_vae.recon, "distance");
  nlohmann::json old = to_json(o);
  old["seq_vae"].erase("recon");
  old.erase("schema");
  EXPECT_EQ(model_options_from_json(old).seq_vae.recon, "gaussian");
}

TEST(VaeInfer, RefiningTheLatentLowersThePhrasesElboAndTouchesNoWeight) {
  // A tiny conv VAE trained a few dozen steps on two phrases, asked about a third it never saw.
  const ModelOptions o = tiny_quick_vae(/*hidden=*/16, /*latent=*/8);
  torch::manual_seed(11);
  Network net = build_network(o, /*dims=*/6);
  const torch::Tensor t = torch::linspace(0, 1, 16).view({1, 16, 1});
  const torch::Tensor seen = torch::cat({torch::sin(6 * t + torch::arange(6).view({1, 1, 6})),
                                         torch::cos(4 * t * torch::arange(1, 7).view({1, 1, 6}))});
  torch::optim::Adam adam(net.seq_vae->parameters(), torch::optim::AdamOptions(1e-2));
  const double sx = 0.05;
  for (int step = 0; step < 40; ++step) {
    adam.zero_grad();
    auto [mu, logvar] = net.seq_vae->encode(seen);
    vae_reconstruction_nll(o.seq_vae, net.seq_vae->decode(mu, 16), seen, sx).mean().backward();
    adam.step();
  }
  net.seq_vae->eval();
  const torch::Tensor unseen = torch::sin(9 * t + 0.5 * torch::arange(6).view({1, 1, 6}));
  auto elbo = [&](const torch::Tensor& mu, const torch::Tensor& logvar) {
    torch::NoGradGuard no_grad;
    const torch::Tensor kl = (-0.5 * (1 + logvar - mu.square() - logvar.exp())).sum(1);
    return (vae_reconstruction_nll(o.seq_vae, net.seq_vae->decode(mu, 16), unseen, sx) + kl).item<double>();
  };
  std::vector<torch::Tensor> before;
  for (auto& p : net.seq_vae->parameters()) {
    p.mutable_grad() = torch::Tensor();  // training's, so that any new one would show
    before.push_back(p.detach().clone());
  }

  net.seq_vae->options.refine_steps = 0;  // the encoder's own guess
  torch::NoGradGuard no_grad;              // as eval and vary call it
  auto [mu0, lv0] = net.seq_vae->infer(unseen, sx);
  auto [enc, enc_lv] = net.seq_vae->encode(unseen);
  EXPECT_TRUE(torch::equal(mu0, enc));
  net.seq_vae->options.refine_steps = 50;
  auto [mu, logvar] = net.seq_vae->infer(unseen, sx);
  EXPECT_TRUE(torch::equal(logvar, lv0));  // σ stays the encoder's
  EXPECT_FALSE(mu.requires_grad());
  EXPECT_LT(elbo(mu, logvar), 0.9 * elbo(mu0, lv0));
  // Phrases refined in one batch (vary's windows) are refined each on its own.
  auto [both, both_lv] = net.seq_vae->infer(torch::cat({unseen, seen}), sx);
  EXPECT_TRUE(torch::allclose(both.narrow(0, 0, 1), mu, 1e-4, 1e-5));
  const auto after = net.seq_vae->parameters();
  for (size_t i = 0; i < after.size(); ++i) {
    EXPECT_TRUE(torch::equal(after[i], before[i])) << i;
    EXPECT_FALSE(after[i].grad().defined()) << i;
  }
  EXPECT_EQ(preset_options(Family::SeqVae, "quick").seq_vae.refine_steps, 50);
  EXPECT_EQ(preset_options(Family::SeqVae, "paper").seq_vae.refine_steps, 0);
  nlohmann::json old = to_json(o);
  old["seq_vae"].erase("refine_steps");
  old.erase("schema");
  EXPECT_EQ(model_options_from_json(old).seq_vae.refine_steps, 0);  // files before it: μ as is
}

// ---- the VAE's regularisers (weight decay, dropout, input noise): off unless asked ----

TEST(VaeRegularise, DropoutDropsOnlyWhileTrainingAndZeroIsTheSameNetwork) {
  SeqVaeOptions o = tiny_conv_vae(/*seq_len=*/16, /*latent=*/4);
  torch::Tensor x = torch::randn({4, 16, 6});  // (B, L, D)
  torch::manual_seed(3);
  SeqVae plain(/*dims=*/6, o);
  o.dropout = 0.5;
  torch::manual_seed(3);
  SeqVae dropping(/*dims=*/6, o);  // the same weights
  plain->train();
  dropping->train();
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(torch::equal(plain->encode(x).first, plain->encode(x).first));
  EXPECT_FALSE(torch::allclose(dropping->encode(x).first, dropping->encode(x).first));
  torch::Tensor z = torch::randn({4, 4});
  EXPECT_FALSE(torch::allclose(dropping->decode(z, 16), plain->decode(z, 16)));
  dropping->eval();
  plain->eval();
  EXPECT_TRUE(torch::allclose(dropping->encode(x).first, plain->encode(x).first));
  EXPECT_TRUE(torch::allclose(dropping->decode(z, 16), plain->decode(z, 16)));
}

TEST(VaeRegularise, TimeReversePlaysTheAskedFractionOfPhrasesBackwards) {
  torch::Tensor x = torch::randn({200, 8, 3});  // (B, L, D)
  EXPECT_TRUE(torch::equal(played_backwards(x, 1.0, 1, 0), x.flip({1})));
  EXPECT_TRUE(torch::equal(played_backwards(x, 0.0, 1, 0), x));
  torch::Tensor half = played_backwards(x, 0.5, 1, 7);
  EXPECT_TRUE(torch::equal(half, played_backwards(x, 0.5, 1, 7)));  // a function of (seed, step)
  int back = 0;
  for (int64_t b = 0; b < x.size(0); ++b) {
    const bool reversed = torch::equal(half[b], x[b].flip({0}));
    EXPECT_TRUE(reversed || torch::equal(half[b], x[b])) << b;
    back += reversed;
  }
  EXPECT_GT(back, 70);
  EXPECT_LT(back, 130);
}

TEST(VaeRegularise, TheLearningRateFallsAlongAHalfCosineToLrEnd) {
  ModelOptions o = preset_options(Family::SeqVae, "paper");
  o.seq_vae.lr = 1e-3;
  EXPECT_EQ(scheduled_lr(o, 900, 1000), 1e-3);  // lr_end 1: constant
  o.seq_vae.lr_end = 0.1;
  EXPECT_DOUBLE_EQ(scheduled_lr(o, 0, 1001), 1e-3);
  EXPECT_NEAR(scheduled_lr(o, 500, 1001), 0.55e-3, 1e-12);
  EXPECT_DOUBLE_EQ(scheduled_lr(o, 1000, 1001), 1e-4);
  for (long long step = 1; step < 1001; ++step)
    EXPECT_LT(scheduled_lr(o, step, 1001), scheduled_lr(o, step - 1, 1001)) << step;
  o.family = Family::Rnn;  // the other families keep their constant rate
  EXPECT_EQ(scheduled_lr(o, 900, 1000), o.rnn.lr);
}

// Sum of squares of a trained model's weights (rank >= 2) and of its biases.
std::pair<double, double> weight_and_bias_squares(const std::string& path) {
  const ModelFile file = read_model_file(path);
  const ModelOptions o = model_options_from_json(file.meta.at("options"));
  Network net = build_network(o, Model::load(path, "cpu").dims());
  load_weights(*net.module(), file.weights, torch::kCPU, path);
  double w = 0, b = 0;
  for (const torch::Tensor& p : net.module()->parameters())
    (p.dim() >= 2 ? w : b) += p.square().sum().item<double>();
  return {w, b};
}

TEST(VaeRegularise, WeightDecayShrinksTheWeightsAndTheModelStillLearns) {
  CHOREO_REQUIRE_SHARED_DATA();
  std::map<double, std::pair<double, double>> squares;
  for (double decay : {0.0, 20.0}) {
    TrainRequest req = tiny_bvh_request(Family::SeqVae, test::scratch_dir(fmt::format("decay-{}", decay)));
    req.options.seq_vae.lr = 3e-3;
    req.options.seq_vae.weight_decay = decay;  // 6 % of each weight per step: visible in 30 steps
    std::vector<double> losses;
    TrainCallbacks cb;
    cb.on_progress = [&](const TrainProgress& p) { losses.push_back(p.step_loss); };
    ASSERT_EQ(train_model(req, cb).status, TrainStatus::Finished);
    EXPECT_LT(losses.back(), losses.front()) << "weight decay " << decay;
    squares[decay] = weight_and_bias_squares(req.out);
    EXPECT_DOUBLE_EQ(Model::load(req.out, "cpu").options().seq_vae.weight_decay, decay);
  }
  // 30 steps of (1 - 0.06): the weights' squares fall by far more than training moves them.
  EXPECT_LT(squares[20.0].first, 0.5 * squares[0.0].first);
  EXPECT_GT(squares[20.0].second, 0.5 * squares[0.0].second);  // biases are not decayed
}

TEST(VaeRegularise, InputNoiseHasTheAskedSpreadAndADenoisingVaeStillLearns) {
  torch::Tensor x = torch::randn({64, 16, 30});  // (B, L, D)
  torch::Tensor noisy = with_noise(x, 0.05, 1, 3);
  EXPECT_TRUE(torch::equal(noisy, with_noise(x, 0.05, 1, 3)));  // a function of (seed, step)
  EXPECT_FALSE(torch::equal(noisy, with_noise(x, 0.05, 1, 4)));
  EXPECT_NEAR((noisy - x).std().item<double>(), 0.05, 0.002);
  EXPECT_NEAR((noisy - x).mean().item<double>(), 0.0, 0.002);
  CHOREO_REQUIRE_SHARED_DATA();
  TrainRequest req = tiny_bvh_request(Family::SeqVae, test::scratch_dir("noise-vae"));
  req.options.seq_vae.lr = 3e-3;
  req.options.seq_vae.input_noise_mm = 20;
  req.options.common.steps = 60;
  std::vector<double> l;
  TrainCallbacks cb;
  cb.on_progress = [&](const TrainProgress& p) { l.push_back(p.step_loss); };
  ASSERT_EQ(train_model(req, cb).status, TrainStatus::Finished);
  ASSERT_EQ(l.size(), 60u);
  EXPECT_LT((l[57] + l[58] + l[59]) / 3, (l[0] + l[1] + l[2]) / 3 / 2);
  EXPECT_DOUBLE_EQ(Model::load(req.out, "cpu").options().seq_vae.input_noise_mm, 20.0);
}

// ---- model files of choreo 0.1 ----

TEST(ModelVersions, AVersionOneFileLoadsWithoutBodyAndSaysSo) {
  CHOREO_REQUIRE_SHARED_DATA();
  ModelFile file = read_model_file(test::tiny_model(Family::SeqVae));
  // What a choreo 0.1 file lacks: the recipe, the body, the seed frames, the v2 option keys.
  for (const char* key : {"recipe", "body", "joints", "seed_frames"}) file.meta.erase(key);
  for (const char* key : {"loss", "recon_mm", "beta", "kl_warmup", "free_bits"})
    file.meta["options"]["seq_vae"].erase(key);
  for (const char* key : {"self_feed", "residual", "travel"}) file.meta["options"]["rnn"].erase(key);
  file.meta["options"].erase("schema");
  const std::string path = test::scratch_dir("v1-model") + "/old.choreo";
  write_model_file(path, file);
  const Model old = Model::load(path, "cpu");
  EXPECT_EQ(old.recipe(), "v1");
  EXPECT_TRUE(old.body().empty());
  EXPECT_FALSE(old.body().has_joints());
  EXPECT_EQ(old.options().seq_vae.loss, "mse");  // trained the 0.1 way: kept that way on resume
  EXPECT_FALSE(old.options().rnn.residual);
  EXPECT_FALSE(old.options().rnn.travel);
  EXPECT_EQ(old.options().rnn.self_feed, 0.0);
  EXPECT_NE(describe_model(read_model_info(path)).find("recipe:      v1"), std::string::npos);
  EXPECT_EQ(sample_phrases(old, 1, 1.0f, 1)[0].frames, old.seq_len());
  // A bone that points outside the model's points is the file's fault, named as such.
  file.meta["body"] = nlohmann::json::parse("[[0, 99, 0.1]]");
  write_model_file(path, file);
  const std::string error = error_of([&] { Model::load(path, "cpu"); });
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("bad bone"), std::string::npos) << error;
  // A joint between bones that do not meet, likewise.
  file = read_model_file(test::tiny_model(Family::SeqVae));
  file.meta["joints"] = nlohmann::json::parse(R"({"up": 1, "bends": [[0, 0, 0.1, 0.2]], "stars": []})");
  write_model_file(path, file);
  const std::string joint_error = error_of([&] { Model::load(path, "cpu"); });
  EXPECT_NE(joint_error.find(path), std::string::npos) << joint_error;
  EXPECT_NE(joint_error.find("bad bend"), std::string::npos) << joint_error;
}

}  // namespace
}  // namespace choreo

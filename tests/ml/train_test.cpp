// Tiny models of each family trained for a few dozen steps on real data (the paper's own dancer,
// shared/data/mariel): learning happens, files round-trip bit-exactly, resuming equals not
// stopping, and broken model files are refused with a clear message.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <thread>
#include <chrono>
#include <atomic>
#include <fstream>

#include "generate/rnn_generate.h"
#include "models/model.h"
#include "models/model_file.h"
#include "models/model_impl.h"
#include "motion/atomic_file.h"
#include "motion/error.h"
#include "generate_test_models.h"
#include "test_support.h"
#include "train/corpus.h"
#include "train/evaluate.h"
#include "train/trainer.h"

namespace choreo {
namespace {

const char* kMariel = "mariel/mariel_selected_15x2000.json";

ModelOptions tiny(Family family) {
  ModelOptions o = preset_options(family, "quick");
  o.rnn.layers = 1;
  o.rnn.hidden = 32;
  o.rnn.lookback = 8;
  o.rnn.chunk = 16;
  o.rnn.batch = 16;
  o.rnn.lr = 3e-3;
  o.pose_ae.lr = 3e-3;
  o.pose_ae.batch = 64;
  o.seq_vae.seq_len = 16;
  o.seq_vae.layers = 1;
  o.seq_vae.hidden = 32;
  o.seq_vae.dense = 32;
  o.seq_vae.latent = 8;
  o.seq_vae.batch = 8;
  o.seq_vae.lr = 3e-3;
  o.common.checkpoint_every = 1000;
  o.common.max_val_windows = 64;
  return o;
}

struct TrainRun {
  TrainResult result;
  std::vector<double> losses;  // one per step
};

TrainRun train(const ModelOptions& o, const std::string& out, long long steps,
          const std::string& resume = "") {
  torch::set_num_threads(1);  // leaves a core for others; also makes runs bit-reproducible
  TrainRequest req;
  req.options = o;
  req.options.common.steps = steps;
  req.data = {test::shared_file(kMariel)};
  req.out = out;
  req.resume = resume;
  req.device = "cpu";
  req.threads = 1;
  req.sampling_fit = test::short_sampling_fit();
  TrainRun run;
  TrainCallbacks cb;
  cb.on_progress = [&](const TrainProgress& p) { run.losses.push_back(p.step_loss); };
  run.result = train_model(req, cb);
  return run;
}

double head_mean(const std::vector<double>& v, size_t n) {
  double s = 0;
  for (size_t i = 0; i < n; ++i) s += v[i];
  return s / n;
}
double tail_mean(const std::vector<double>& v, size_t n) {
  double s = 0;
  for (size_t i = v.size() - n; i < v.size(); ++i) s += v[i];
  return s / n;
}

// Returns the model file.
std::string expect_learns(const ModelOptions& options, long long steps, const std::string& name) {
  const Family family = options.family;
  std::string dir = test::scratch_dir("learn_" + name);
  TrainRun r = train(options, dir + "/m.choreo", steps);
  EXPECT_EQ(r.result.status, TrainStatus::Finished) << r.result.message;
  EXPECT_EQ(r.losses.size(), size_t(steps));
  if (r.losses.size() != size_t(steps)) return "";
  double first = head_mean(r.losses, 3), last = tail_mean(r.losses, 3);
  EXPECT_LT(last, first / 2) << to_string(family) << ": loss " << first << " -> " << last;
  EXPECT_TRUE(std::filesystem::exists(dir + "/m.choreo"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/m.best.choreo"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/m.choreo.metrics.jsonl"));
  return dir + "/m.choreo";
}

void expect_learns(Family family, long long steps) {
  CHOREO_REQUIRE_SHARED_DATA();
  expect_learns(tiny(family), steps, to_string(family));
}

TEST(Train, RnnLossFallsByHalf) { expect_learns(Family::Rnn, 40); }
TEST(Train, PoseAeLossFallsByHalf) { expect_learns(Family::PoseAe, 40); }
TEST(Train, SeqVaeLossFallsByHalf) { expect_learns(Family::SeqVae, 40); }

// The LSTM VAE (the paper's) through models/lstm_bptt.h in bfloat16 where the CPU multiplies
// it (its default), and in fp32 with --no-bf16; the model file says which.
TEST(Train, LstmSeqVaeLearnsInBf16AndInFp32) {
  CHOREO_REQUIRE_SHARED_DATA();
  for (bool bf16 : {true, false}) {
    ModelOptions o = tiny(Family::SeqVae);
    o.seq_vae.arch = "lstm";
    o.seq_vae.bf16 = bf16;
    const std::string model = expect_learns(o, 40, bf16 ? "lstm_vae_bf16" : "lstm_vae_fp32");
    EXPECT_EQ(read_model_info(model).meta["options"]["seq_vae"]["bf16"], bf16);
  }
}

TEST(Train, RnnSlidingWindowModeLearns) {
  CHOREO_REQUIRE_SHARED_DATA();
  ModelOptions o = tiny(Family::Rnn);
  o.rnn.mode = RnnMode::Windows;
  o.rnn.predict = 2;
  TrainRun r = train(o, test::scratch_dir("rnn_windows") + "/m.choreo", 40);
  EXPECT_LT(tail_mean(r.losses, 3), head_mean(r.losses, 3) / 2);
}

std::vector<torch::Tensor> parameters_of(const std::string& path) {
  Model m = Model::load(path, "cpu");
  std::vector<torch::Tensor> out;
  for (auto& p : ModelInternals::of(m).net.module()->parameters())
    out.push_back(p.detach().clone());
  return out;
}

void expect_resume_identical(ModelOptions o) {
  std::string dir = test::scratch_dir(std::string("resume_") + to_string(o.family));
  train(o, dir + "/straight.choreo", 20);
  train(o, dir + "/split.choreo", 10);
  TrainRun second = train(o, dir + "/split.choreo", 20, dir + "/split.choreo");
  EXPECT_EQ(second.losses.size(), 10u);
  auto a = parameters_of(dir + "/straight.choreo"), b = parameters_of(dir + "/split.choreo");
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(torch::equal(a[i], b[i])) << "parameter " << i;
  EXPECT_EQ(read_model_info(dir + "/split.choreo").meta["training"]["step"], 20);
}

TEST(Train, ResumeEqualsUninterruptedRnn) {
  CHOREO_REQUIRE_SHARED_DATA();
  expect_resume_identical(tiny(Family::Rnn));
}

TEST(Train, ResumeEqualsUninterruptedSeqVae) {
  CHOREO_REQUIRE_SHARED_DATA();
  expect_resume_identical(tiny(Family::SeqVae));  // covers the rotation and the VAE noise
}

TEST(Train, StopFlagSavesCheckpoint) {
  CHOREO_REQUIRE_SHARED_DATA();
  std::string out = test::scratch_dir("stop") + "/m.choreo";
  std::atomic<bool> stop{false};
  TrainRequest req;
  req.options = tiny(Family::PoseAe);
  req.options.common.steps = 1000;
  req.data = {test::shared_file(kMariel)};
  req.out = out;
  req.threads = 1;
  req.device = "cpu";
  TrainCallbacks cb;
  cb.stop = &stop;
  cb.on_progress = [&](const TrainProgress& p) { if (p.step == 4) stop = true; };
  TrainResult r = train_model(req, cb);
  EXPECT_EQ(r.status, TrainStatus::Interrupted);
  EXPECT_EQ(r.steps, 5);  // the flag is read after the step that follows it
  EXPECT_EQ(read_model_info(out).meta["training"]["step"], 5);
}

int temporaries_beside(const std::string& path) {
  namespace fs = std::filesystem;
  int n = 0;
  const std::string prefix = "." + fs::path(path).filename().string() + ".tmp";
  for (const auto& e : fs::directory_iterator(fs::path(path).parent_path()))
    n += e.path().filename().string().rfind(prefix, 0) == 0;
  return n;
}

TrainRequest tiny_rnn_request(const std::string& out, long long steps) {
  TrainRequest req;
  req.options = tiny(Family::Rnn);
  req.options.common.steps = steps;
  req.data = {test::shared_file(kMariel)};
  req.out = out;
  req.device = "cpu";
  req.threads = 1;
  req.sampling_fit = test::short_sampling_fit();
  return req;
}

TEST(Train, AStopDuringTheSamplingFitKeepsTheTrainedModelWithoutIt) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string out = test::scratch_dir("stop_fit") + "/m.choreo";
  TrainRequest req = tiny_rnn_request(out, 12);
  std::atomic<bool> stop{false};
  std::vector<std::string> lines;
  TrainCallbacks cb;
  cb.stop = &stop;
  cb.on_log = [&](const std::string& line) {
    lines.push_back(line);
    if (line.rfind("sampling: fitting", 0) == 0) stop = true;  // as Ctrl-C would, mid-run
  };
  const TrainResult r = train_model(req, cb);
  EXPECT_EQ(r.status, TrainStatus::Interrupted);
  EXPECT_NE(r.message.find("interrupted while fitting the σ scale at step 12"), std::string::npos)
      << r.message;
  for (const std::string& line : lines) EXPECT_EQ(line.rfind("sampling: σ scale", 0), std::string::npos);
  // The model of the last step, complete and loadable, without a fit; nothing half-written.
  const Model m = Model::load(out, "cpu");
  EXPECT_EQ(m.meta().training.step, 12);
  EXPECT_FALSE(m.fitted_sigma_scale().has_value());
  EXPECT_NO_THROW(Model::load(best_checkpoint_path(out), "cpu"));
  EXPECT_EQ(temporaries_beside(out), 0);
  // Resuming the finished run fits it.
  req.resume = out;
  EXPECT_EQ(train_model(req).status, TrainStatus::Finished);
  EXPECT_TRUE(Model::load(out, "cpu").fitted_sigma_scale().has_value());
}

// A finished RNN is fitted in memory and written once, complete: its σ in the file, the last
// validation record in the log after it.
TEST(Train, AFinishedRnnIsWrittenCompleteWithItsFitAndItsLastRecord) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string out = test::scratch_dir("fit_once") + "/m.choreo";
  const TrainResult r = train_model(tiny_rnn_request(out, 12));
  ASSERT_EQ(r.status, TrainStatus::Finished) << r.message;
  const Model m = Model::load(out, "cpu");
  EXPECT_EQ(m.meta().training.step, 12);
  EXPECT_TRUE(m.fitted_sigma_scale().has_value());
  EXPECT_GT(m.meta().sigma_speed_ratio, 0.0);
  std::ifstream log(out + ".metrics.jsonl");
  std::string line, last;
  while (std::getline(log, line)) last = line;
  ASSERT_FALSE(last.empty());
  EXPECT_EQ(nlohmann::json::parse(last)["step"], 12);
  EXPECT_EQ(temporaries_beside(out), 0);
}

TEST(Train, TheSamplingFitStopsMidTrialAndReportsIt) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Model model = Model::load(test::tiny_model(Family::Rnn), "cpu");
  SigmaFitOptions o;  // the full fit: many seconds of rollouts for this model
  std::atomic<bool> stop{false};
  o.stop = &stop;
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    stop = true;
  });
  const SigmaFit fit = fit_sampling(model, 0.01, 0.001, o);
  stopper.join();
  EXPECT_EQ(fit.status, FitStatus::Interrupted);
  EXPECT_LT(fit.noise_times_tried, int(o.noise_times.size()));
  stop = true;  // set before: not one trial
  EXPECT_EQ(fit_sampling(model, 0.01, 0.001, o).trials, 0);
}

TEST(Train, AStopWhilePreparingTheDataWritesNothing) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string out = test::scratch_dir("stop_prepare") + "/m.choreo";
  TrainRequest req = tiny_rnn_request(out, 12);
  std::atomic<bool> stop{true};
  TrainCallbacks cb;
  cb.stop = &stop;
  const TrainResult r = train_model(req, cb);
  EXPECT_EQ(r.status, TrainStatus::Interrupted);
  EXPECT_EQ(r.steps, 0);
  EXPECT_NE(r.message.find("before training began"), std::string::npos) << r.message;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(Train, ARunTooShortForItsSamplingFitGeneratesAtTheDefaults) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string out = test::scratch_dir("fit_budget") + "/m.choreo";
  TrainRequest req = tiny_rnn_request(out, 4);
  req.sampling_fit.training_share = 1e-9;  // less than the first trial would take
  std::string said;
  TrainCallbacks cb;
  cb.on_log = [&](const std::string& line) {
    if (line.rfind("sampling: ", 0) == 0) said += line + "\n";
  };
  EXPECT_EQ(train_model(req, cb).status, TrainStatus::Finished);
  EXPECT_NE(said.find("sampling: not fitted: one trial"), std::string::npos) << said;
  const Model m = Model::load(out, "cpu");
  EXPECT_FALSE(m.fitted_sigma_scale().has_value());
  RnnGenerateOptions g;
  g.frames = 5;
  EXPECT_FLOAT_EQ(generate_rnn(m, nullptr, 0, g).sigma_scale, kDefaultSigmaScale);
}

TEST(Train, ATimeBudgetEndsTheRunEarlyWithAUsableCheckpoint) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("time_budget");
  TrainRequest req;
  req.options = tiny(Family::PoseAe);
  req.options.common.steps = 100000;
  req.data = {test::shared_file(kMariel)};
  req.out = dir + "/m.choreo";
  req.device = "cpu";
  req.threads = 1;
  req.max_seconds = 1e-6;  // out of time after the first step
  TrainResult r = train_model(req);
  EXPECT_EQ(r.status, TrainStatus::Finished);
  EXPECT_EQ(r.steps, 1);
  EXPECT_NE(r.message.find("time budget"), std::string::npos) << r.message;
  EXPECT_EQ(Model::load(req.out, "cpu").meta().training.step, 1);
  req.max_seconds = -1;
  EXPECT_THROW(train_model(req), Error);
}

TEST(Train, ResumeKeepsOnlyWholeRecordsUpToItsCheckpoint) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string out = test::scratch_dir("trim") + "/m.choreo";
  ModelOptions o = tiny(Family::PoseAe);
  o.common.checkpoint_every = 2;
  ASSERT_EQ(train(o, out, 4).result.status, TrainStatus::Finished);
  // What a run killed after step 4's checkpoint, or a damaged log, may hold past it.
  append_line(out + ".metrics.jsonl", R"({"step": 99})");
  append_line(out + ".metrics.jsonl", R"({"step": "x"})");
  append_line(out + ".metrics.jsonl", "not a record");
  { std::ofstream(out + ".metrics.jsonl", std::ios::app) << R"({"step": 5)"; }
  ASSERT_EQ(train(o, out, 6, out).result.status, TrainStatus::Finished);
  std::ifstream log(out + ".metrics.jsonl");
  std::vector<long long> steps;
  for (std::string line; std::getline(log, line);)
    steps.push_back(nlohmann::json::parse(line)["step"].get<long long>());
  EXPECT_EQ(steps, (std::vector<long long>{2, 4, 6}));
}

TEST(Train, DivergingLossStopsAndKeepsTheLastGoodCheckpoint) {
  CHOREO_REQUIRE_SHARED_DATA();
  std::string out = test::scratch_dir("diverge") + "/m.choreo";
  ModelOptions o = tiny(Family::SeqVae);
  // The largest rate allowed: Adam moves every weight by ~10 a step, and the VAE's exp(log σ²)
  // overflows within a few steps.
  o.seq_vae.lr = 10;
  o.common.checkpoint_every = 1;
  TrainRun r = train(o, out, 50);
  ASSERT_EQ(r.result.status, TrainStatus::Diverged) << r.result.message;
  EXPECT_LT(r.result.steps, 50);
  ASSERT_GE(r.result.steps, 1);
  const std::string kept = "; training stopped, the last good checkpoint (step " +
                           std::to_string(r.result.steps) + ") is kept in " + out;
  EXPECT_EQ(r.result.message.rfind("loss became ", 0), 0u) << r.result.message;
  EXPECT_NE(r.result.message.find(kept), std::string::npos) << r.result.message;
  // The checkpoint is the one before the bad step, and it still loads.
  EXPECT_EQ(read_model_info(out).meta["training"]["step"], r.result.steps);
  EXPECT_NO_THROW(Model::load(out));
}

TEST(ModelFile, SaveLoadGivesBitIdenticalOutputs) {
  CHOREO_REQUIRE_SHARED_DATA();
  std::string dir = test::scratch_dir("roundtrip");
  train(tiny(Family::PoseAe), dir + "/ae.choreo", 5);
  Model a = Model::load(dir + "/ae.choreo", "cpu");
  // Rewriting the file from the loaded weights and loading again changes nothing.
  ModelFile f = read_model_file(dir + "/ae.choreo");
  f.weights = save_weights(*ModelInternals::of(a).net.module());
  write_model_file(dir + "/again.choreo", f);
  Model b = Model::load(dir + "/again.choreo", "cpu");
  std::vector<float> x(size_t(a.dims()) * 7);
  for (size_t i = 0; i < x.size(); ++i) x[i] = float(std::sin(0.37 * double(i)));
  std::vector<float> za = a.encode(x.data(), 7), zb = b.encode(x.data(), 7);
  EXPECT_EQ(za, zb);
  EXPECT_EQ(a.decode(za.data(), 7), b.decode(zb.data(), 7));
  EXPECT_EQ(za.size(), size_t(7 * a.latent()));
  EXPECT_EQ(a.points(), 15);
  EXPECT_EQ(a.like().names.size(), 15u);
}

TEST(ModelFile, RnnRolloutAndVaePhrases) {
  CHOREO_REQUIRE_SHARED_DATA();
  std::string dir = test::scratch_dir("facade");
  ModelOptions o = tiny(Family::Rnn);
  o.rnn.pca = 0.95;
  train(o, dir + "/rnn.choreo", 3);
  Model rnn = Model::load(dir + "/rnn.choreo", "cpu");
  ASSERT_TRUE(rnn.pca().has_value());
  EXPECT_LT(rnn.pca()->components, rnn.dims());
  std::vector<float> seed(size_t(rnn.dims()) * 8, 0.1f);
  RolloutOptions ro;
  ro.frames = 12;
  ro.seed = 5;
  std::vector<float> out = rnn.rollout(seed.data(), 8, ro);
  EXPECT_EQ(out.size(), size_t(12 * rnn.dims()));
  EXPECT_EQ(out, rnn.rollout(seed.data(), 8, ro));  // deterministic for a seed
  // The PCA kept 95 % of the variance: its inverse reconstructs the real frames to within 5 %.
  Corpus c = load_corpus({test::shared_file(kMariel)}, {}, rnn.pipeline().options, &rnn.pipeline());
  std::vector<float> back = rnn.pca()->inverse(rnn.pca()->transform(c.data.data(), int(c.rows)).data(),
                                               int(c.rows));
  std::vector<double> mean(size_t(c.dims), 0.0);
  for (long long r = 0; r < c.rows; ++r)
    for (int d = 0; d < c.dims; ++d) mean[size_t(d)] += c.data[size_t(r * c.dims + d)] / double(c.rows);
  double residual = 0, total = 0;
  for (size_t i = 0; i < c.data.size(); ++i) {
    residual += (back[i] - c.data[i]) * (back[i] - c.data[i]);
    total += (c.data[i] - mean[i % size_t(c.dims)]) * (c.data[i] - mean[i % size_t(c.dims)]);
  }
  EXPECT_LT(residual / total, 0.08);  // fitted on the training 80 %, scored on all frames

  MixtureProposal p = rnn.propose(seed.data(), 8);
  EXPECT_EQ(p.weights.size(), 3u);
  EXPECT_EQ(p.means.size(), size_t(3 * rnn.dims()));

  train(tiny(Family::SeqVae), dir + "/vae.choreo", 3);
  Model vae = Model::load(dir + "/vae.choreo", "cpu");
  std::vector<float> phrase(size_t(vae.seq_len()) * vae.dims(), 0.2f), mu, logvar;
  vae.encode_phrase(phrase.data(), &mu, &logvar);
  EXPECT_EQ(mu.size(), size_t(vae.latent()));
  EXPECT_EQ(vae.decode_phrase(mu.data()).size(), phrase.size());
  EXPECT_THROW(vae.encode(phrase.data(), 1), Error);
}

TEST(ModelFile, EvaluationReportsHeldOutError) {
  CHOREO_REQUIRE_SHARED_DATA();
  std::string dir = test::scratch_dir("eval");
  train(tiny(Family::Rnn), dir + "/rnn.choreo", 5);
  EvalRequest req;
  req.model = dir + "/rnn.choreo";
  req.data = {test::shared_file(kMariel)};
  req.threads = 1;
  EvalResult r = evaluate_model(req);
  EXPECT_EQ(r.family, Family::Rnn);
  EXPECT_GT(r.frames, 300);  // 20 % of 2000 frames
  ASSERT_TRUE(r.nll.has_value());
  EXPECT_TRUE(std::isfinite(*r.nll));
  EXPECT_GT(r.mpjpe, 0.0);
  EXPECT_FALSE(r.mpjpe_mm.has_value());  // the mariel slice carries no unit
}

TEST(ModelFile, EvaluationOfARefiningVaeReportsTheEncodersErrorBesideIt) {
  CHOREO_REQUIRE_SHARED_DATA();
  std::string dir = test::scratch_dir("eval-refine");
  ModelOptions o = tiny(Family::SeqVae);  // the quick preset's refine_steps, 50
  ASSERT_EQ(o.seq_vae.refine_steps, 50);
  train(o, dir + "/vae.choreo", 20);
  EvalRequest req;
  req.model = dir + "/vae.choreo";
  req.data = {test::shared_file(kMariel)};
  req.threads = 1;
  EvalResult r = evaluate_model(req);
  ASSERT_TRUE(r.encoder_mpjpe.has_value());
  EXPECT_LT(r.mpjpe, *r.encoder_mpjpe);  // the refined latents reconstruct better
  EXPECT_TRUE(r.to_json().contains("encoder_mpjpe"));
  o.seq_vae.refine_steps = 0;
  train(o, dir + "/plain.choreo", 20);
  req.model = dir + "/plain.choreo";
  r = evaluate_model(req);
  EXPECT_FALSE(r.encoder_mpjpe.has_value());
  EXPECT_FALSE(r.to_json().contains("encoder_mpjpe"));
}

// --- broken files ---

std::string write_bytes(const std::string& name, const std::string& bytes) {
  std::string path = test::scratch_dir("broken") + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::string error_of(const std::string& path) {
  try {
    read_model_info(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(ModelFile, RefusesBadMagic) {
  std::string p = write_bytes("bad.choreo", "PK\x03\x04 this is a zip, not a model, padded out....");
  EXPECT_EQ(error_of(p), p + ": not a choreo model file (bad magic)");
}

TEST(ModelFile, RefusesNewerVersion) {
  ModelFile f;
  f.meta = {{"family", "rnn"}};
  std::string dir = test::scratch_dir("version");
  write_model_file(dir + "/m.choreo", f);
  std::string bytes = read_file(dir + "/m.choreo");
  bytes[8] = 3;
  std::string p = write_bytes("v3.choreo", bytes);
  EXPECT_EQ(error_of(p), p + ": written by format version 3, this choreo reads up to 1");
}

TEST(ModelFile, RefusesTruncatedWeights) {
  ModelFile f;
  f.meta = {{"family", "pose-ae"}};
  f.weights = std::string(1000, 'w');
  std::string dir = test::scratch_dir("trunc");
  write_model_file(dir + "/m.choreo", f);
  std::string bytes = read_file(dir + "/m.choreo");
  std::string p = write_bytes("t.choreo", bytes.substr(0, bytes.size() - 900));
  EXPECT_EQ(error_of(p), p + ": truncated: metadata says 1000 bytes of weights, file has 100");
  std::string q = write_bytes("h.choreo", bytes.substr(0, 12));
  EXPECT_EQ(error_of(q), q + ": truncated: the header needs 40 bytes, file has 12");
}

TEST(ModelFile, RefusesCorruptWeights) {
  CHOREO_REQUIRE_SHARED_DATA();
  std::string dir = test::scratch_dir("corrupt");
  train(tiny(Family::PoseAe), dir + "/m.choreo", 2);
  ModelFile f = read_model_file(dir + "/m.choreo");
  for (size_t i = 100; i < f.weights.size(); i += 7) f.weights[i] ^= 0x5a;
  write_model_file(dir + "/c.choreo", f);
  try {
    Model::load(dir + "/c.choreo", "cpu");
    FAIL() << "corrupt weights were accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/c.choreo: weights do not match"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace choreo

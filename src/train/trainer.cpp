// The training loop shared by the three families. Reads top to bottom: prepare the data once
// into one tensor, build windows (start offsets, never copies), then step / validate /
// checkpoint. Every random choice is a pure function of (seed, epoch) or (seed, step), so a run
// resumed from a checkpoint at step k continues exactly as the uninterrupted run would.
//
// Legend: B batch, L window length, D model dims, P points.
#include "train/trainer.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <thread>

#include "models/model_file.h"
#include "models/lstm_bptt.h"
#include "models/network.h"
#include "motion/atomic_file.h"
#include "motion/error.h"
#include "generate/sigma_fit.h"
#include "preprocess/axes.h"
#include "preprocess/body.h"
#include "preprocess/facing.h"
#include "preprocess/placement.h"
#include "preprocess/pca.h"
#include "preprocess/windows.h"
#include "train/corpus.h"
#include "train/distributed.h"
#include "train/heap_reuse.h"
#include "train/losses.h"
#include "train/thread_policy.h"

namespace choreo {

std::string best_checkpoint_path(const std::string& out) {
  std::filesystem::path p(out);
  std::string ext = p.extension().string();
  return (p.parent_path() / (p.stem().string() + ".best" + (ext.empty() ? ".choreo" : ext))).string();
}

namespace {

using Clock = std::chrono::steady_clock;

// Evenly spaced subset of at most `limit` windows: validation cost stays bounded, stays fixed.
std::vector<Window> thin(const std::vector<Window>& w, int limit) {
  if (limit <= 0 || int(w.size()) <= limit) return w;
  std::vector<Window> out;
  for (int i = 0; i < limit; ++i) out.push_back(w[size_t(double(i) * w.size() / limit)]);
  return out;
}

torch::Tensor global_starts(const std::vector<Window>& w, const Corpus& c) {
  std::vector<int64_t> s;
  s.reserve(w.size());
  for (const Window& x : w) s.push_back(c.offsets[size_t(x.take)] + x.start);
  return torch::tensor(s, torch::kInt64);
}

// Keeps the records of a metrics log up to `last_step`, the step of the checkpoint a run
// resumes from: records after it describe training that the checkpoint does not hold, and a
// final line without its newline is what a kill mid-append leaves.
void trim_metrics_log(const std::string& path, long long last_step) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return;
  const std::string text = read_file(path);
  std::string kept;
  size_t begin = 0;
  for (size_t end; (end = text.find('\n', begin)) != std::string::npos; begin = end + 1) {
    const std::string line = text.substr(begin, end - begin);
    nlohmann::json rec = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (rec.is_object() && rec.contains("step") && rec["step"].is_number_integer() &&
        rec["step"].get<long long>() <= last_step)
      kept += line + "\n";
  }
  if (kept.size() != text.size()) write_file_atomically(path, kept);
}

int family_epochs(const ModelOptions& o) {
  if (o.common.epochs > 0) return o.common.epochs;
  switch (o.family) {
    case Family::Rnn: return o.rnn.epochs;
    case Family::PoseAe: return o.pose_ae.epochs;
    case Family::SeqVae: return o.seq_vae.epochs;
  }
  return 1;
}

// The sequence VAE's loss sums over whole phrases, and one batch now and then sends its gradient
// norm up a thousandfold: the conv VAE on Bandai-Namco went from a validation loss of 180 to 470
// (lr 1e-3), or diverged outright with --recon-mm 5, after a single such step. Steps whose norm
// exceeds 4x the running mean of the norms are scaled down to it; ordinary steps are untouched.
// Scale-free: no threshold to tune per dataset. The running mean restarts on --resume.
struct GradientSpikeGuard {
  double mean = 0;
  long long seen = 0;
  void clip(const std::vector<torch::Tensor>& params) {
    constexpr long long kWarmup = 20;
    const double limit = 4.0 * mean;
    const double norm =
        seen < kWarmup ? torch::nn::utils::clip_grad_norm_(params, 1e30)
                       : torch::nn::utils::clip_grad_norm_(params, limit);
    if (!std::isfinite(norm)) return;
    const double kept = seen < kWarmup ? norm : std::min(norm, limit);
    mean = seen == 0 ? kept : 0.98 * mean + 0.02 * kept;
    ++seen;
  }
};

double family_lr(const ModelOptions& o) {
  return o.family == Family::Rnn ? o.rnn.lr : o.family == Family::PoseAe ? o.pose_ae.lr : o.seq_vae.lr;
}

// Decoupled weight decay (Loshchilov & Hutter, AdamW) on top of the Adam step: Adam's own
// weight_decay adds to the gradient, which its per-weight scaling then mostly cancels. Biases
// keep their values: they set offsets, not the network's capacity. Kept beside Adam rather than
// switching to torch::optim::AdamW so that checkpoints written before resume with their state.
void decay_weights(const std::vector<torch::Tensor>& params, double rate) {
  torch::NoGradGuard no_grad;
  for (const torch::Tensor& p : params)
    if (p.dim() >= 2) p.mul_(1.0 - rate);
}

int family_batch(const ModelOptions& o) {
  return o.family == Family::Rnn ? o.rnn.batch
         : o.family == Family::PoseAe ? o.pose_ae.batch : o.seq_vae.batch;
}

}  // namespace

// A function of the step alone, so that --resume carries on along the same curve.
double scheduled_lr(const ModelOptions& o, long long step, long long total_steps) {
  const double lr = family_lr(o);
  if (o.family != Family::SeqVae || o.seq_vae.lr_end >= 1.0 || total_steps <= 1) return lr;
  const double t = std::min(1.0, double(step) / double(total_steps - 1));
  return lr * (o.seq_vae.lr_end + (1.0 - o.seq_vae.lr_end) * 0.5 * (1.0 + std::cos(M_PI * t)));
}

namespace {

// The σ fit of the RNN just written to req.out (after `trained` seconds of training), stored
// into the file; a stop during it leaves the file as it was and the run interrupted.
void fit_sampling_of(const TrainRequest& req, const TrainCallbacks& cb, double dancer_step,
                     double dancer_jerk, double trained, long long step, TrainResult* result) {
  auto log = [&](const std::string& s) { if (cb.on_log) cb.on_log(s); };
  SigmaFitOptions o = req.sampling_fit;
  o.stop = cb.stop;
  if (o.max_seconds <= 0 && o.training_share > 0) o.max_seconds = o.training_share * trained;
  log(o.max_seconds > 0
          ? fmt::format("sampling: fitting the σ scale and noise time (at most {:.1f} s, {:.0f} % "
                        "of the training's {:.1f} s)", o.max_seconds, 100 * o.training_share, trained)
          : std::string("sampling: fitting the σ scale and noise time"));
  const SigmaFit fit = fit_sampling(Model::load(req.out, "cpu"), dancer_step, dancer_jerk, o);
  switch (fit.status) {
    case FitStatus::Fitted: {
      ModelFile f = read_model_file(req.out);
      f.meta["sampling"] = {{"sigma_scale", fit.sigma_scale}, {"speed_ratio", fit.speed_ratio},
                            {"noise_seconds", fit.noise_seconds}, {"jerk_ratio", fit.jerk_ratio}};
      write_model_file(req.out, f);
      const int times = int(o.noise_times.size());
      log(fmt::format("sampling: σ scale {:.3f} and noise {:.3f} s, at which unprompted takes move "
                      "at {:.2f}x the dancer's speed (aimed at {:.2f}x) and {:.2f}x its jerk "
                      "(fitted in {:.1f} s: {} trials at {} of {} noise times{})",
                      fit.sigma_scale, fit.noise_seconds, fit.speed_ratio, o.target,
                      fit.jerk_ratio, fit.seconds, fit.trials, fit.noise_times_tried, times,
                      fit.noise_times_tried < times ? ", as many as the time allowed" : ""));
      return;
    }
    case FitStatus::OutOfTime:
      log(fmt::format("sampling: not fitted: one trial ({} takes of {:.0f} s) takes about {:.1f} s "
                      "and the fit may take {:.1f} s; generation uses σ scale {:.2f} and noise "
                      "{:.2f} s (a longer run fits them; --fit-share 0 fits without a limit)",
                      o.count, o.seconds, fit.trial_seconds, o.max_seconds, kDefaultSigmaScale,
                      kDefaultNoiseSeconds));
      return;
    case FitStatus::Interrupted:
      result->status = TrainStatus::Interrupted;
      result->message = fmt::format("interrupted while fitting the σ scale at step {}; the model "
                                    "is saved in {} without it (resume from it to fit it)",
                                    step, req.out);
      return;
  }
}

}  // namespace

TrainResult train_model(const TrainRequest& req, const TrainCallbacks& cb) {
  auto log = [&](const std::string& s) { if (cb.on_log) cb.on_log(s); };
  if (req.out.empty()) throw_bad_argument("train: out (the model file to write) is required");
  if (req.data.empty()) throw_bad_argument("train: data needs at least one file or directory");
  // Each step's freed tensors stay in the heap for the next (train/heap_reuse.h: 14 paper-VAE
  // steps took 24.0 s re-faulting them, 14.7 s without).
  HeapReuse keep_freed_memory;

  // --- what to train: fresh options, or everything from the file being resumed ---
  ModelOptions options = req.options;
  ModelFile resumed;
  ModelMeta was;  // the metadata of the file being resumed
  const bool resuming = !req.resume.empty();
  std::optional<PipelineState> fitted;
  std::optional<Pca> pca;
  if (resuming) {
    resumed = read_model_file(req.resume);
    was = model_meta_from_json(resumed.meta, req.resume);
    ModelOptions stored = was.options;
    // Only the length of the run may change on resume; the architecture comes from the file.
    stored.common.steps = req.options.common.steps;
    stored.common.epochs = req.options.common.epochs;
    stored.common.checkpoint_every = req.options.common.checkpoint_every;
    options = stored;
    fitted = was.pipeline;
    pca = was.pca;
    if (resumed.optimizer.empty())
      throw_bad_input(req.resume, "cannot resume: the file holds no optimizer state");
  }
  validate(options);
  if (const char* clash = travel_clash(options); clash && !resuming) {
    log(fmt::format("warning: {}: training without --travel-velocity (generated takes dance on the spot)", clash));
    options.rnn.travel_velocity = false;
  }
  const CommonOptions& common = options.common;

  if (req.threads < 0)
    throw_bad_argument(fmt::format("threads must be >= 1 (or 0 for the automatic choice), got {}",
                                   req.threads));
  if (!(req.max_seconds >= 0 && std::isfinite(req.max_seconds)))
    throw_bad_argument(fmt::format("the time budget must be a finite number of seconds >= 0 (0 = none), got {}",
                                   req.max_seconds));
  if (req.max_seconds > 0 && req.distributed.enabled())
    throw_bad_argument("a time budget cannot be used in distributed training (every rank must "
                       "stop at the same step): give --steps instead");
  torch::Device device = pick_device(req.device);

  // --- data, prepared once ---
  PipelineOptions popt;
  // A travelling RNN learns where the dancer goes, so its frames keep their place in the room.
  popt.center = common.center && !(options.family == Family::Rnn && options.rnn.travel);
  if (!popt.center) options.common.center = false;
  popt.normalize = common.normalize;
  popt.remove_orientation = common.remove_orientation;
  Corpus corpus;
  try {
    corpus = load_corpus(req.data, req.read, popt, fitted ? &*fitted : nullptr, cb.stop);
  } catch (const Error& e) {
    // The quick VAE turns every phrase to face forward by default; a figure whose hips and
    // shoulders have no recognisable names (a bare NPY) learns every facing instead.
    const bool preset_default = !fitted && options.family == Family::SeqVae &&
                                options.preset == "quick" && popt.remove_orientation &&
                                std::string(e.what()).find("cannot remove orientation") != std::string::npos;
    if (!preset_default) throw;
    log("warning: no left/right hips or shoulders found by name: the phrases keep their facing "
        "and every batch is turned at random instead (the setting rotate = false turns that off)");
    options.common.remove_orientation = popt.remove_orientation = false;
    options.seq_vae.rotate = true;
    corpus = load_corpus(req.data, req.read, popt, nullptr, cb.stop);
  }
  // Reading and preparing the takes can take seconds: a stop meanwhile ends the run before
  // anything is written.
  const auto stop_requested = [&] { return cb.stop && cb.stop->load(); };
  const auto interrupted_before_training = [&] {
    TrainResult r;
    r.status = TrainStatus::Interrupted;
    r.message = "interrupted while preparing the data, before training began (nothing written)";
    return r;
  };
  if (stop_requested()) return interrupted_before_training();
  if (resuming) {
    const std::string before = was.data.value("fingerprint", "");
    if (before != corpus.fingerprint["fingerprint"].get<std::string>())
      log(fmt::format("warning: the data differs from what {} was trained on ({} vs {})",
                      req.resume, corpus.fingerprint["fingerprint"].get<std::string>(), before));
  }

  LossSetup setup;
  setup.options = options;
  setup.pipeline = corpus.pipeline;
  setup.dims = corpus.dims;
  int length = 1, stride = 1, val_stride = 1;
  switch (options.family) {
    case Family::Rnn:
      if (options.rnn.mode == RnnMode::Windows) {
        length = options.rnn.lookback + options.rnn.predict;
      } else {
        length = options.rnn.chunk + options.rnn.predict;
        stride = options.rnn.chunk;
      }
      break;
    case Family::PoseAe: break;
    case Family::SeqVae:
      // A phrase replayed faster reads more frames: (l - 1) * time_warp + 1 of them.
      length = time_warped_window(options.seq_vae);
      stride = options.seq_vae.stride;
      val_stride = options.seq_vae.seq_len;
      break;
  }
  WindowSplit split = split_windows(corpus.frames_per_take, length, stride, common.val_split);
  // Validation: the RNN is always scored on sliding windows (m context frames, the next n), so
  // both training modes are judged by the same number.
  // The VAE is validated on phrases at their own speed.
  int val_length = options.family == Family::Rnn      ? options.rnn.lookback + options.rnn.predict
                   : options.family == Family::SeqVae ? options.seq_vae.seq_len
                                                      : length;
  WindowSplit vsplit = split_windows(corpus.frames_per_take, val_length, val_stride, common.val_split);
  if (split.train.empty())
    throw_bad_input(corpus.files.front(),
                    fmt::format("too short to train: no training window of {} frames fits the "
                                "first {:.0f} % of any take", length, 100 * (1 - common.val_split)));
  std::vector<Window> val_windows = thin(vsplit.validation, common.max_val_windows);

  // The dancer's bone lengths, and a stretch of real frames for unprompted generation: both
  // go into the model file so that generation never needs the training files again.
  const BodyModel body = fit_body(corpus.data.data(), corpus.rows, corpus.like,
                                  corpus.pipeline.static_points, up_index(corpus.pipeline.up));
  std::vector<float> seed_frames;  // (seed_rows, D)
  std::vector<float> seed_steps;   // (seed_rows, 2)
  int seed_rows = 0;
  long long first_seed = 0;
  {
    size_t longest = 0;
    for (size_t i = 0; i < corpus.frames_per_take.size(); ++i)
      if (corpus.frames_per_take[i] > corpus.frames_per_take[longest]) longest = i;
    const int have = int(corpus.frames_per_take[longest] * (1 - common.val_split));
    const int want = std::min(have, 128);
    const long long first = corpus.offsets[longest] + (have - want) / 2;
    seed_frames.assign(corpus.data.begin() + first * corpus.dims,
                       corpus.data.begin() + (first + want) * corpus.dims);
    first_seed = first;
    seed_rows = want;
  }
  // A travelling RNN keeps the point and the gain it was first trained with.
  std::optional<float> travel_gain;
  int travel_at = -1;
  float travel_max = 0.0f;
  std::vector<float> travel;  // (rows, 2)
  if (options.family == Family::Rnn && options.rnn.travel_velocity) {
    const bool kept = resuming && was.travels();
    // The frames' centre (preprocess/pipeline.h, travel_steps, says why not another point).
    travel_at = kept ? was.travel_point : -1;
    travel = corpus_travel_steps(corpus, travel_at);
    travel_gain = kept ? was.travel_gain : fit_step_gain(corpus, travel);
    travel_max = kept ? was.travel_max_step : longest_step(travel);
    seed_steps.assign(travel.begin() + first_seed * 2, travel.begin() + (first_seed + seed_rows) * 2);
    log(fmt::format("travel: the frames' centre steps proposed beside the pose, at gain {:.3g}",
                    *travel_gain));
  }
  // Only an RNN feeds itself its own frames, so only it needs to be kept in place.
  const Placement placement =
      options.family == Family::Rnn
          ? fit_placement(corpus.data.data(), corpus.rows, corpus.points,
                          corpus.pipeline.static_points, corpus.pipeline.up,
                          corpus.pipeline.options.center)
          : Placement{};
  // How far and how smoothly the dancer's points move per frame: the RNN's σ scale and noise
  // time are fitted against them.
  const bool rnn = options.family == Family::Rnn;
  const double dancer_step =
      rnn ? mean_frame_step(corpus.data.data(), corpus.frames_per_take, corpus.dims) : 0.0;
  const double dancer_jerk =
      rnn ? mean_frame_jerk(corpus.data.data(), corpus.frames_per_take, corpus.dims) : 0.0;
  if (!body.empty())
    log(fmt::format("body: {} bones of fixed length, {} bend ranges, {} rigid stars (generation "
                    "keeps them)", body.bones.size(), body.bends.size(), body.stars.size()));

  // One contiguous tensor (rows, D) on the device; the host copy is released.
  torch::Tensor data =
      torch::from_blob(corpus.data.data(), {corpus.rows, corpus.dims}, torch::kFloat32).clone();
  std::vector<float>().swap(corpus.data);
  if (options.family == Family::Rnn && options.rnn.pca > 0) {
    if (!pca) {
      // Fit on the training frames only: validation stays unseen.
      WindowSplit frames = split_windows(corpus.frames_per_take, 1, 1, common.val_split);
      torch::Tensor rows = data.index_select(0, global_starts(frames.train, corpus)).contiguous();
      pca = fit_pca(rows.data_ptr<float>(), int(rows.size(0)), corpus.dims, options.rnn.pca);
      log(fmt::format("PCA: {} components keep {:.1f} % of the variance", pca->components,
                      100 * pca->explained));
    }
    std::vector<float> codes = pca->transform(data.data_ptr<float>(), int(data.size(0)));
    data = torch::from_blob(codes.data(), {corpus.rows, pca->components}, torch::kFloat32).clone();
  }
  if (travel_gain) {
    std::vector<float> rows = with_steps(data.data_ptr<float>(), corpus.rows, int(data.size(1)),
                                         travel.data(), *travel_gain);
    data = torch::from_blob(rows.data(), {corpus.rows, data.size(1) + 2}, torch::kFloat32).clone();
  }
  data = data.to(device);
  const int64_t model_dims = data.size(1);
  setup.model_dims = model_dims;
  if (options.common.mirror) {
    const std::vector<int> partners = mirror_partners(corpus.like);
    if (partners.empty() || model_dims != corpus.dims) {
      log(partners.empty() ? "warning: no Left/Right point names to pair: training without mirror images"
                           : "warning: mirror images need point coordinates alone, not PCA codes or centre steps: training without them");
      options.common.mirror = setup.options.common.mirror = false;
    } else {
      enable_mirror(setup, partners);
      const long long pairs =
          std::count_if(partners.begin(), partners.end(), [i = 0](int p) mutable { return p > i++; });
      log(fmt::format("mirror: half the windows reflected left for right ({} pairs of points)", pairs));
    }
  }
  ThreadChoice threads;
  if (req.threads > 0) {
    threads.threads = req.threads;
    threads.gemm_mflop = largest_step_gemm_mflop(options, int(model_dims));
    threads.pool = compute_pool(options, cpu_has_bf16_matmul());
    threads.reason = fmt::format("{} (requested) in {}'s pool", req.threads, to_string(threads.pool));
  } else {
    threads = choose_threads(options, int(model_dims), current_machine(), req.serving);
  }
  set_compute_threads(threads.torch_threads(), threads.blas_threads());
  log(fmt::format("threads: {}", threads.reason));
  // Said only where it matters: the LSTM VAE on a CPU (the conv VAE and CUDA are fp32 anyway).
  if (options.family == Family::SeqVae && options.seq_vae.bf16 && options.seq_vae.arch == "lstm" &&
      device.is_cpu())
    log(cpu_has_bf16_matmul()
            ? "bf16: the LSTMs' matrix products in bfloat16 (gates, cell state and weights fp32; "
              "--no-bf16 for fp32)"
            : "fp32: this CPU has no bfloat16 matrix instructions (AVX512_BF16 or AMX)");
  torch::Tensor train_starts = global_starts(split.train, corpus).to(device);
  torch::Tensor val_starts = global_starts(val_windows, corpus).to(device);

  const int batch = family_batch(options);
  const int64_t n_train = train_starts.size(0);
  const DistributedOptions& dist = req.distributed;
  // Each rank sees its shard (shard_windows drops the tail so all ranks step equally).
  const int64_t n_local = dist.enabled() ? n_train / dist.world_size : n_train;
  if (n_local < 1)
    throw_bad_argument(fmt::format("train: {} training windows cannot be shared by {} ranks",
                                   n_train, dist.world_size));
  const long long steps_per_epoch = (n_local + batch - 1) / batch;
  const long long total_steps =
      common.steps > 0 ? common.steps : (long long)family_epochs(options) * steps_per_epoch;
  setup.total_steps = total_steps;

  // --- model and optimizer ---
  torch::manual_seed(common.seed);
  Network net = build_network(options, model_dims);
  auto module = net.module();
  if (resuming) load_weights(*module, resumed.weights, torch::kCPU, req.resume);
  module->to(device);
  torch::optim::Adam adam(module->parameters(), torch::optim::AdamOptions(family_lr(options)));
  if (resuming) load_optimizer(adam, resumed.optimizer, req.resume);
  // Every rank loads the same --resume file; broadcasting rank 0's weights makes the start
  // identical even if a rank's file differed.
  std::unique_ptr<ProcessGroup> group;
  std::unique_ptr<GradientAverager> averager;
  if (dist.enabled()) {
    log(fmt::format("rank {}/{}: joining {}:{} ({})", dist.rank, dist.world_size,
                    dist.master_addr, dist.master_port, distributed_backend_name()));
    group = std::make_unique<ProcessGroup>(dist);
    std::vector<torch::Tensor> params = module->parameters();
    {
      torch::NoGradGuard no_grad;
      std::vector<torch::Tensor> cpu;
      for (auto& p : params) cpu.push_back(p.detach().to(torch::kCPU).contiguous());
      group->broadcast(cpu, 0);
      for (size_t i = 0; i < params.size(); ++i) params[i].copy_(cpu[i]);
    }
    averager = std::make_unique<GradientAverager>(*group, params);
  }
  const bool writes_files = dist.is_main();
  if (stop_requested()) return interrupted_before_training();

  long long step = 0;
  double best_val = -1.0, last_val = -1.0, seconds_before = 0.0;
  bool have_best = false;  // an NLL can be negative: no sentinel value means "none yet"
  long long best_step = 0, last_checkpoint_step = -1;
  nlohmann::json history = nlohmann::json::array();
  if (resuming) {
    const TrainingRecord& t = was.training;
    step = t.step;
    best_val = t.best_val_loss;
    best_step = t.best_step;
    have_best = best_step > 0;
    last_val = t.val_loss;
    seconds_before = t.seconds;
    history = t.history;
    last_checkpoint_step = step;
    log(fmt::format("resuming {} at step {} of {}", req.resume, step, total_steps));
  }

  // --- checkpoints ---
  const std::string metrics_path = req.out + ".metrics.jsonl";
  if (writes_files) {
    // A run killed mid-save leaves its temporary files behind; this run owns these paths now.
    for (const std::string& p : {req.out, best_checkpoint_path(req.out), metrics_path})
      remove_stale_temporaries(p);
    if (req.write_metrics) {
      if (resuming)
        trim_metrics_log(metrics_path, step);
      else
        write_file_atomically(metrics_path, std::string_view());
    }
  }
  auto t0 = Clock::now();
  double running_loss = 0.0;
  long long running_count = 0;
  double last_loss = 0.0;
  long long frames_seen = 0;
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };

  // The sequence VAE's latent space as the dancer's phrases fill it, per unit over (up to 1024
  // evenly spaced) training phrases: the mean of μ and the standard deviation of z (the spread
  // of μ and the posterior's own variance together). Generation measures σ in these units, so
  // that "1σ" is one standard deviation of real phrases whatever the KL weight made of the
  // prior; a unit whose μ barely varies (std < 0.01) is inactive.
  nlohmann::json latent_stats;
  long long latent_stats_step = -1;
  auto vae_latent_stats = [&](long long at_step) -> const nlohmann::json& {
    if (options.family != Family::SeqVae || at_step == latent_stats_step) return latent_stats;
    latent_stats_step = at_step;
    torch::NoGradGuard no_grad;
    module->eval();
    const int64_t n = std::min<int64_t>(train_starts.size(0), 1024);
    torch::Tensor pick = torch::linspace(0, double(train_starts.size(0) - 1), n).to(torch::kInt64);
    torch::Tensor starts = train_starts.index_select(0, pick.to(train_starts.device()));
    std::vector<torch::Tensor> mus, variances;
    for (int64_t i = 0; i < n; i += 256) {
      torch::Tensor s = starts.narrow(0, i, std::min<int64_t>(256, n - i));
      auto [mu_i, logvar_i] = net.seq_vae->encode(gather_windows(data, s, options.seq_vae.seq_len));
      mus.push_back(mu_i);
      variances.push_back(logvar_i.exp());
    }
    module->train();
    torch::Tensor mu = torch::cat(mus, 0).to(torch::kCPU);  // (n, Z)
    // The aggregate posterior's spread: Var z = Var E[z|x] + E Var[z|x] (total variance).
    torch::Tensor spread = n > 1 ? mu.std(0) : torch::zeros({mu.size(1)});
    torch::Tensor total = (spread.square() + torch::cat(variances, 0).to(torch::kCPU).mean(0)).sqrt();
    torch::Tensor mean = mu.mean(0);
    std::vector<float> m(mean.data_ptr<float>(), mean.data_ptr<float>() + mean.numel());
    std::vector<float> d(total.data_ptr<float>(), total.data_ptr<float>() + total.numel());
    std::vector<float> d_mu(spread.data_ptr<float>(), spread.data_ptr<float>() + spread.numel());
    int active = 0;
    for (float v : d_mu) active += v > 0.01f;
    for (float& v : d) v = std::max(v, 1e-3f);
    for (float& v : d_mu) v = std::max(v, 1e-3f);
    latent_stats = {{"mean", m}, {"std", d}, {"mu_std", d_mu}, {"active_units", active},
                    {"phrases", n}};
    return latent_stats;
  };

  auto make_meta = [&](long long at_step) {
    ModelMeta meta;
    meta.options = options;
    meta.pipeline = corpus.pipeline;
    meta.pca = pca;
    meta.shape = corpus.like;
    meta.body = body;
    meta.placement = placement;
    meta.seed_frames = seed_frames;
    meta.seed_rows = seed_rows;
    if (travel_gain) {
      meta.travel_gain = *travel_gain;
      meta.travel_point = travel_at;
      meta.travel_max_step = travel_max;
      meta.seed_steps = seed_steps;
    }
    if (options.family == Family::SeqVae) {
      const nlohmann::json& ls = vae_latent_stats(at_step);
      meta.latent_stats =
          LatentStats{ls["mean"].get<std::vector<float>>(), ls["std"].get<std::vector<float>>(),
                      ls["mu_std"].get<std::vector<float>>(), ls["active_units"].get<int>(),
                      ls["phrases"].get<long long>()};
    }
    meta.data = corpus.fingerprint;
    TrainingRecord& t = meta.training;
    t.step = at_step;
    t.total_steps = total_steps;
    t.steps_per_epoch = steps_per_epoch;
    t.loss = last_loss;
    t.val_loss = last_val;
    t.best_val_loss = best_val;
    t.best_step = best_step;
    t.seconds = seconds_before + elapsed();
    t.train_windows = n_train;
    t.val_windows = val_starts.size(0);
    t.device = device.str();
    t.threads = threads.threads;
    t.threads_reason = threads.reason;
    t.history = history;
    return to_json(meta);
  };
  auto save = [&](const std::string& path, long long at_step) {
    if (!writes_files) return;  // rank 0 alone writes checkpoints and the final model
    ModelFile f;
    f.meta = make_meta(at_step);
    // Weights and optimizer state are always stored as CPU tensors: a CUDA-trained model loads
    // on a CPU-only machine.
    module->to(torch::kCPU);
    f.weights = save_weights(*module);
    module->to(device);
    f.optimizer = save_optimizer(adam);
    write_model_file(path, f);
  };

  auto validate_now = [&]() -> double {
    torch::NoGradGuard no_grad;
    module->eval();
    double sum = 0.0;
    int64_t count = 0;
    const int64_t vb = std::max(batch, 256);
    for (int64_t i = 0; i < val_starts.size(0); i += vb) {
      torch::Tensor s = val_starts.narrow(0, i, std::min(vb, val_starts.size(0) - i));
      torch::Tensor l = validation_loss(net, setup, data, s);
      sum += l.item<double>() * s.size(0);
      count += s.size(0);
    }
    module->train();
    return count ? sum / count : -1.0;
  };

  TrainResult result;
  {
    WindowSplit frames = split_windows(corpus.frames_per_take, 1, 1, common.val_split);
    result.train_frames = (long long)frames.train.size();
  }
  log(fmt::format("{}: {} takes, {} frames ({} training windows, {} validation), {} dims{}, "
                  "{} steps ({} per epoch) on {}",
                  to_string(options.family), corpus.files.size(), corpus.rows, n_train,
                  val_starts.size(0), corpus.dims,
                  pca           ? fmt::format(" -> {} PCA components", pca->components)
                  : travel_gain ? std::string(" + 2 centre steps")
                                : std::string(),
                  total_steps, steps_per_epoch, device.str()));

  module->train();
  torch::Tensor order;
  long long order_epoch = -1;
  const long long frames_per_window = frames_per_step_window(setup, length);
  GradientSpikeGuard guard;
  while (step < total_steps) {
    const long long epoch = step / steps_per_epoch;
    const long long pos = step % steps_per_epoch;
    if (epoch != order_epoch) {
      std::vector<int64_t> perm(static_cast<size_t>(n_train));
      std::iota(perm.begin(), perm.end(), 0);
      std::mt19937_64 rng(common.seed * 1000003ull + uint64_t(epoch) * 7919ull + 17ull);
      std::shuffle(perm.begin(), perm.end(), rng);
      if (dist.enabled()) {
        std::vector<size_t> mine = shard_windows(size_t(n_train), uint64_t(common.seed),
                                                 int(epoch), dist.rank, dist.world_size);
        perm.assign(mine.begin(), mine.end());
      }
      order = torch::tensor(perm, torch::kInt64).to(device);
      order_epoch = epoch;
    }
    const int64_t begin = pos * batch;
    const int64_t count = std::min<int64_t>(batch, n_local - begin);
    torch::Tensor starts = train_starts.index_select(0, order.narrow(0, begin, count));  // (B)

    adam.zero_grad();
    torch::Tensor loss = training_loss(net, setup, data, starts, common.seed, step);
    const double loss_value = loss.item<double>();
    if (!std::isfinite(loss_value)) {
      result.status = TrainStatus::Diverged;
      result.message =
          last_checkpoint_step >= 0
              ? fmt::format("loss became {} at step {} (epoch {}); training stopped, the last good "
                            "checkpoint (step {}) is kept in {}", loss_value, step + 1, epoch + 1,
                            last_checkpoint_step, req.out)
              : fmt::format("loss became {} at step {} (epoch {}); training stopped before any "
                            "checkpoint was written (try a lower lr)", loss_value, step + 1,
                            epoch + 1);
      break;
    }
    loss.backward();
    if (averager) averager->average();  // mean gradient over ranks: the step of batch N·B
    if (options.family == Family::SeqVae) guard.clip(module->parameters());
    const double lr_now = scheduled_lr(options, step, total_steps);
    if (lr_now != family_lr(options))
      for (auto& group : adam.param_groups())
        static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr_now);
    adam.step();
    if (options.family == Family::SeqVae && options.seq_vae.weight_decay > 0)
      decay_weights(module->parameters(), lr_now * options.seq_vae.weight_decay);
    ++step;
    last_loss = loss_value;
    running_loss += loss_value;
    ++running_count;
    frames_seen += count * frames_per_window;

    // An epoch end checkpoints only when epochs are long: a small corpus has epochs of a few
    // steps, and validating after each of them made validation most of the training time.
    const bool end_of_epoch =
        (step % steps_per_epoch) == 0 && steps_per_epoch >= common.checkpoint_every;
    const bool stopping = cb.stop && cb.stop->load();
    const bool out_of_time = req.max_seconds > 0 && elapsed() >= req.max_seconds && step < total_steps;
    const bool checkpoint = step % common.checkpoint_every == 0 || step == total_steps ||
                            end_of_epoch || out_of_time;
    TrainProgress p;
    p.epoch = int(epoch + 1);
    p.step = step;
    p.total_steps = total_steps;
    p.steps_per_epoch = steps_per_epoch;
    p.loss = running_loss / running_count;
    p.step_loss = loss_value;
    if (checkpoint) {
      last_val = validate_now();
      p.validated = true;
      nlohmann::json rec = {{"step", step}, {"epoch", double(step) / steps_per_epoch},
                            {"loss", p.loss}, {"val_loss", last_val},
                            {"seconds", seconds_before + elapsed()},
                            {"frames_per_s", frames_seen / std::max(1e-9, elapsed())},
                            {"threads", threads.threads}};
      history.push_back(rec);
      if (history.size() > 500) history.erase(history.begin());
      running_loss = 0.0;
      running_count = 0;
      if (!have_best || last_val < best_val) {
        have_best = true;
        best_val = last_val;
        best_step = step;
        save(best_checkpoint_path(req.out), step);
      }
      save(req.out, step);
      last_checkpoint_step = step;
      // After the checkpoint: a kill in between leaves the log one record behind the model,
      // never ahead of it, so a resumed run never repeats a step in the log.
      if (writes_files && req.write_metrics) append_line(metrics_path, rec.dump());
    } else if (stopping) {
      // Saved at once, not validated first: 2048 validation windows of a paper-size RNN take
      // seconds, and a stop is to end within one.
      save(req.out, step);
      last_checkpoint_step = step;
    }
    p.val_loss = last_val;
    p.best_val_loss = best_val;
    p.frames_per_second = frames_seen / std::max(1e-9, elapsed());
    double per_step = elapsed() / double(step - (resuming ? was.training.step : 0));
    p.eta_seconds = per_step * double(total_steps - step);
    if (cb.on_progress) cb.on_progress(p);
    if (stopping) {
      result.status = TrainStatus::Interrupted;
      result.message = fmt::format("interrupted at step {}; checkpoint saved to {} (resume from it "
                                   "to continue)", step, req.out);
      break;
    }
    if (out_of_time) {
      result.message = fmt::format("the time budget of {:.1f} min ran out at step {} of {}; resume "
                                   "from {} to train on", req.max_seconds / 60, step, total_steps, req.out);
      log(result.message);
      break;
    }
  }
  if (step == total_steps && last_checkpoint_step != step) save(req.out, step);
  // The RNN's own σ scale and noise time (generate/sigma_fit.h), from rollouts of the model
  // just written, in a share of the training's time; a resumed run fits them again when it
  // ends. A run that did not finish is not fitted.
  if (rnn && writes_files && step > 0 && dancer_step > 0 && dancer_jerk > 0 &&
      result.status == TrainStatus::Finished) {
    const double trained = elapsed();
    fit_sampling_of(req, cb, dancer_step, dancer_jerk, seconds_before + trained, step, &result);
    result.sampling_fit_seconds = elapsed() - trained;
  }
  if (options.family == Family::SeqVae && writes_files && step > 0) {
    const nlohmann::json& ls = vae_latent_stats(step);
    log(fmt::format("latent: {} of {} units active (std of μ over {} phrases > 0.01)",
                    ls.value("active_units", 0), options.seq_vae.latent, ls.value("phrases", 0)));
  }

  result.steps = step;
  result.final_loss = last_loss;
  result.best_val_loss = best_val;
  result.seconds = elapsed();
  result.frames_per_second = frames_seen / std::max(1e-9, elapsed());
  result.best_path = best_checkpoint_path(req.out);
  return result;
}

}  // namespace choreo

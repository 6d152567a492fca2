// The training loop every family shares, as named stages read top to bottom: what to train
// (fresh or resumed) and the data prepared once into one tensor with windows as start offsets,
// never copies (both in train/training_data.h), the network and its optimizer, the loop (step /
// validate / checkpoint), and a self-feeding family's σ fit before the model's one final write. What differs between families
// is asked of their descriptors (train/families/family_training.h). Every random choice is a pure function of (seed, epoch) or (seed, step), so a run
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
#include "train/distributed.h"
#include "train/heap_reuse.h"
#include "train/training_data.h"
#include "train/families/family_training.h"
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

// Decoupled weight decay (Loshchilov & Hutter, AdamW) on top of the Adam step: Adam's own
// weight_decay adds to the gradient, which its per-weight scaling then mostly cancels. Biases
// keep their values: they set offsets, not the network's capacity. Kept beside Adam rather than
// switching to torch::optim::AdamW so that checkpoints written before resume with their state.
void decay_weights(const std::vector<torch::Tensor>& params, double rate) {
  torch::NoGradGuard no_grad;
  for (const torch::Tensor& p : params)
    if (p.dim() >= 2) p.mul_(1.0 - rate);
}

using Log = std::function<void(const std::string&)>;

// ---------------------------------------------------------------------------------------------
// Stage 3: the threads, the network and its optimizer (joined to the other ranks when
// distributed).

ThreadChoice pick_threads(const TrainRequest& req, const ModelOptions& options, int model_dims,
                          const torch::Device& device, const Log& log) {
  ThreadChoice threads;
  if (req.threads > 0) {
    threads.threads = req.threads;
    threads.gemm_mflop = largest_step_gemm_mflop(options, model_dims);
    threads.pool = compute_pool(options, cpu_has_bf16_matmul());
    threads.reason = fmt::format("{} (requested) in {}'s pool", req.threads, to_string(threads.pool));
  } else {
    threads = choose_threads(options, model_dims, current_machine(), req.serving);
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
  return threads;
}

struct Learner {
  Network net;
  std::shared_ptr<torch::nn::Module> module;
  std::unique_ptr<torch::optim::Adam> adam;
  std::unique_ptr<ProcessGroup> group;
  std::unique_ptr<GradientAverager> averager;  // the mean gradient over ranks
};

Learner build_learner(const TrainRequest& req, const ModelOptions& options, int64_t model_dims,
                      const ResumedRun& resumed, const torch::Device& device, const Log& log) {
  Learner l;
  torch::manual_seed(options.common.seed);
  l.net = build_network(options, model_dims);
  l.module = l.net.module();
  if (resumed.active) load_weights(*l.module, resumed.file.weights, torch::kCPU, req.resume);
  l.module->to(device);
  const double lr = family_training(options.family).lr_at(options, 0, 1);
  l.adam = std::make_unique<torch::optim::Adam>(l.module->parameters(), torch::optim::AdamOptions(lr));
  if (resumed.active) load_optimizer(*l.adam, resumed.file.optimizer, req.resume);
  const DistributedOptions& dist = req.distributed;
  if (!dist.enabled()) return l;
  // Every rank loads the same --resume file; broadcasting rank 0's weights makes the start
  // identical even if a rank's file differed.
  log(fmt::format("rank {}/{}: joining {}:{} ({})", dist.rank, dist.world_size, dist.master_addr,
                  dist.master_port, distributed_backend_name()));
  l.group = std::make_unique<ProcessGroup>(dist);
  std::vector<torch::Tensor> params = l.module->parameters();
  {
    torch::NoGradGuard no_grad;
    std::vector<torch::Tensor> cpu;
    for (auto& p : params) cpu.push_back(p.detach().to(torch::kCPU).contiguous());
    l.group->broadcast(cpu, 0);
    for (size_t i = 0; i < params.size(); ++i) params[i].copy_(cpu[i]);
  }
  l.averager = std::make_unique<GradientAverager>(*l.group, params);
  return l;
}

// ---------------------------------------------------------------------------------------------
// Stage 4: the loop (step, validate, checkpoint), and stage 5: the σ fit of a family that feeds
// itself, on the model in memory, before its one final write.

class TrainingRun {
 public:
  TrainingRun(const TrainRequest& req, const TrainCallbacks& cb, ModelOptions options,
              TrainingData data, Learner learner, ThreadChoice threads, torch::Device device,
              const ResumedRun& resumed)
      : req_(req), cb_(cb), options_(std::move(options)), family_(family_training(options_.family)),
        d_(std::move(data)), l_(std::move(learner)), threads_(std::move(threads)), device_(device),
        writes_files_(req.distributed.is_main()), metrics_path_(req.out + ".metrics.jsonl") {
    const DistributedOptions& dist = req.distributed;
    batch_ = family_.batch(options_);
    base_lr_ = family_.lr_at(options_, 0, 1);
    weight_decay_ = family_.weight_decay ? family_.weight_decay(options_) : 0.0;
    n_train_ = d_.train_starts.size(0);
    // Each rank sees its shard (shard_windows drops the tail so all ranks step equally).
    n_local_ = dist.enabled() ? n_train_ / dist.world_size : n_train_;
    steps_per_epoch_ = (n_local_ + batch_ - 1) / batch_;
    const CommonOptions& common = options_.common;
    const long long epochs = common.epochs > 0 ? common.epochs : family_.epochs(options_);
    total_steps_ = common.steps > 0 ? common.steps : epochs * steps_per_epoch_;
    d_.setup.total_steps = total_steps_;
    if (resumed.active) {
      const TrainingRecord& t = resumed.meta.training;
      step_ = first_step_ = t.step;
      best_val_ = t.best_val_loss;
      best_step_ = t.best_step;
      have_best_ = best_step_ > 0;
      last_val_ = t.val_loss;
      seconds_before_ = t.seconds;
      history_ = t.history;
      last_checkpoint_step_ = step_;
      log(fmt::format("resuming {} at step {} of {}", req.resume, step_, total_steps_));
    }
  }

  TrainResult run();

 private:
  void log(const std::string& s) const { if (cb_.on_log) cb_.on_log(s); }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }
  void open_files();
  const LatentStats& latent_stats_at(long long step);
  ModelMeta meta_at(long long step);
  ModelFile model_file(const ModelMeta& meta);
  void save(const std::vector<std::string>& paths);
  double validate_now();
  torch::Tensor batch_starts(long long step);
  bool train_one_step(TrainResult& result);
  nlohmann::json validation_record(double loss);
  void fit_and_write(TrainResult& result);

  const TrainRequest& req_;
  const TrainCallbacks& cb_;
  ModelOptions options_;
  const FamilyTraining& family_;
  TrainingData d_;
  Learner l_;
  ThreadChoice threads_;
  torch::Device device_;
  const bool writes_files_;  // rank 0 alone writes checkpoints and the final model
  const std::string metrics_path_;
  int batch_ = 1;
  int64_t n_train_ = 0, n_local_ = 0;
  long long steps_per_epoch_ = 1, total_steps_ = 0;
  long long step_ = 0, first_step_ = 0;
  double best_val_ = -1.0, last_val_ = -1.0, seconds_before_ = 0.0;
  bool have_best_ = false;  // an NLL can be negative: no sentinel value means "none yet"
  long long best_step_ = 0, last_checkpoint_step_ = -1;
  nlohmann::json history_ = nlohmann::json::array();
  Clock::time_point t0_ = Clock::now();
  double running_loss_ = 0.0, last_loss_ = 0.0;
  long long running_count_ = 0, frames_seen_ = 0;
  torch::Tensor order_;
  long long order_epoch_ = -1;
  GradientSpikeGuard guard_;
  double base_lr_ = 0.0;       // the optimizer's own; a schedule sets each step's where it differs
  double weight_decay_ = 0.0;  // per unit of lr; 0 = none
  std::optional<LatentStats> latent_stats_;
  long long latent_stats_step_ = -1;
};

void TrainingRun::open_files() {
  if (!writes_files_) return;
  // A run killed mid-save leaves its temporary files behind; this run owns these paths now.
  for (const std::string& p : {req_.out, best_checkpoint_path(req_.out), metrics_path_})
    remove_stale_temporaries(p);
  if (!req_.write_metrics) return;
  if (!req_.resume.empty())
    trim_metrics_log(metrics_path_, step_);
  else
    write_file_atomically(metrics_path_, std::string_view());
}

const LatentStats& TrainingRun::latent_stats_at(long long step) {
  if (!latent_stats_ || step != latent_stats_step_) {
    latent_stats_ = family_.latent_stats(l_.net, options_, d_.data, d_.train_starts);
    latent_stats_step_ = step;
  }
  return *latent_stats_;
}

// The one owner of what a model file says about itself.
ModelMeta TrainingRun::meta_at(long long step) {
  ModelMeta meta;
  meta.options = options_;
  meta.pipeline = d_.corpus.pipeline;
  meta.pca = d_.pca;
  meta.shape = d_.corpus.like;
  meta.body = d_.body;
  meta.placement = d_.placement;
  meta.seed_frames = d_.seed_frames;
  meta.seed_rows = d_.seed_rows;
  if (d_.travel_gain) {
    meta.travel_gain = *d_.travel_gain;
    meta.travel_point = d_.travel_at;
    meta.travel_max_step = d_.travel_max;
    meta.seed_steps = d_.seed_steps;
  }
  if (family_.latent_stats) meta.latent_stats = latent_stats_at(step);
  meta.data = d_.corpus.fingerprint;
  TrainingRecord& t = meta.training;
  t.step = step;
  t.total_steps = total_steps_;
  t.steps_per_epoch = steps_per_epoch_;
  t.loss = last_loss_;
  t.val_loss = last_val_;
  t.best_val_loss = best_val_;
  t.best_step = best_step_;
  t.seconds = seconds_before_ + elapsed();
  t.train_windows = n_train_;
  t.val_windows = d_.val_starts.size(0);
  t.device = device_.str();
  t.threads = threads_.threads;
  t.threads_reason = threads_.reason;
  t.history = history_;
  return meta;
}

ModelFile TrainingRun::model_file(const ModelMeta& meta) {
  ModelFile f;
  f.meta = to_json(meta);
  // Weights and optimizer state are always stored as CPU tensors: a CUDA-trained model loads
  // on a CPU-only machine.
  l_.module->to(torch::kCPU);
  f.weights = save_weights(*l_.module);
  l_.module->to(device_);
  f.optimizer = save_optimizer(*l_.adam);
  return f;
}

// The model at this step, built once however many of `paths` it goes to; rank 0 alone writes
// checkpoints and the final model, so the other ranks build nothing.
void TrainingRun::save(const std::vector<std::string>& paths) {
  if (!writes_files_ || paths.empty()) return;
  const ModelFile file = model_file(meta_at(step_));
  for (const std::string& path : paths) write_model_file(path, file);
}

double TrainingRun::validate_now() {
  torch::NoGradGuard no_grad;
  l_.module->eval();
  double sum = 0.0;
  int64_t count = 0;
  const int64_t vb = std::max(batch_, 256);
  const torch::Tensor& starts = d_.val_starts;
  for (int64_t i = 0; i < starts.size(0); i += vb) {
    torch::Tensor s = starts.narrow(0, i, std::min(vb, starts.size(0) - i));
    torch::Tensor l = family_.validation_loss(l_.net, d_.setup, d_.data, s);
    sum += l.item<double>() * s.size(0);
    count += s.size(0);
  }
  l_.module->train();
  return count ? sum / count : -1.0;
}

// The training windows of this step's batch: each epoch's order a pure function of (seed,
// epoch), so that a resumed run continues exactly as the uninterrupted one would.
torch::Tensor TrainingRun::batch_starts(long long step) {
  const long long epoch = step / steps_per_epoch_, pos = step % steps_per_epoch_;
  const uint64_t seed = options_.common.seed;
  if (epoch != order_epoch_) {
    std::vector<int64_t> perm(static_cast<size_t>(n_train_));
    std::iota(perm.begin(), perm.end(), 0);
    std::mt19937_64 rng(seed * 1000003ull + uint64_t(epoch) * 7919ull + 17ull);
    std::shuffle(perm.begin(), perm.end(), rng);
    const DistributedOptions& dist = req_.distributed;
    if (dist.enabled()) {
      std::vector<size_t> mine =
          shard_windows(size_t(n_train_), seed, int(epoch), dist.rank, dist.world_size);
      perm.assign(mine.begin(), mine.end());
    }
    order_ = torch::tensor(perm, torch::kInt64).to(device_);
    order_epoch_ = epoch;
  }
  const int64_t begin = pos * batch_;
  const int64_t count = std::min<int64_t>(batch_, n_local_ - begin);
  return d_.train_starts.index_select(0, order_.narrow(0, begin, count));  // (B)
}

// One optimizer step; false (and result says why) when the loss is no longer finite.
bool TrainingRun::train_one_step(TrainResult& result) {
  torch::Tensor starts = batch_starts(step_);
  l_.adam->zero_grad();
  torch::Tensor loss = family_.training_loss(l_.net, d_.setup, d_.data, starts, options_.common.seed, step_);
  const double loss_value = loss.item<double>();
  if (!std::isfinite(loss_value)) {
    const long long epoch = step_ / steps_per_epoch_;
    result.status = TrainStatus::Diverged;
    result.message =
        last_checkpoint_step_ >= 0
            ? fmt::format("loss became {} at step {} (epoch {}); training stopped, the last good "
                          "checkpoint (step {}) is kept in {}", loss_value, step_ + 1, epoch + 1,
                          last_checkpoint_step_, req_.out)
            : fmt::format("loss became {} at step {} (epoch {}); training stopped before any "
                          "checkpoint was written (try a lower lr)", loss_value, step_ + 1,
                          epoch + 1);
    return false;
  }
  loss.backward();
  if (l_.averager) l_.averager->average();  // mean gradient over ranks: the step of batch N·B
  if (family_.guards_gradient_spikes) guard_.clip(l_.module->parameters());
  const double lr_now = family_.lr_at(options_, step_, total_steps_);
  if (lr_now != base_lr_)
    for (auto& group : l_.adam->param_groups())
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr_now);
  l_.adam->step();
  if (weight_decay_ > 0) decay_weights(l_.module->parameters(), lr_now * weight_decay_);
  ++step_;
  last_loss_ = loss_value;
  running_loss_ += loss_value;
  ++running_count_;
  frames_seen_ += starts.size(0) * family_.frames_per_window(options_);
  return true;
}

nlohmann::json TrainingRun::validation_record(double loss) {
  nlohmann::json rec = {{"step", step_}, {"epoch", double(step_) / steps_per_epoch_},
                        {"loss", loss}, {"val_loss", last_val_},
                        {"seconds", seconds_before_ + elapsed()},
                        {"frames_per_s", frames_seen_ / std::max(1e-9, elapsed())},
                        {"threads", threads_.threads}};
  history_.push_back(rec);
  if (history_.size() > 500) history_.erase(history_.begin());
  return rec;
}

TrainResult TrainingRun::run() {
  open_files();
  t0_ = Clock::now();
  TrainResult result;
  result.train_frames = d_.train_frames;
  log(fmt::format("{}: {} takes, {} frames ({} training windows, {} validation), {} dims{}, "
                  "{} steps ({} per epoch) on {}",
                  to_string(options_.family), d_.corpus.files.size(), d_.corpus.rows, n_train_,
                  d_.val_starts.size(0), d_.corpus.dims,
                  d_.pca          ? fmt::format(" -> {} PCA components", d_.pca->components)
                  : d_.travel_gain ? std::string(" + 2 centre steps")
                                   : std::string(),
                  total_steps_, steps_per_epoch_, device_.str()));
  // A family that feeds itself has its σ fitted on the model in memory after the last step;
  // the model file is then written once, complete (fit_and_write).
  const bool fits = family_.feeds_itself && writes_files_ && d_.dancer_step > 0 && d_.dancer_jerk > 0;
  bool final_deferred = false;
  nlohmann::json final_record;
  const CommonOptions& common = options_.common;
  l_.module->train();
  while (step_ < total_steps_) {
    if (!train_one_step(result)) break;
    // An epoch end checkpoints only when epochs are long: a small corpus has epochs of a few
    // steps, and validating after each of them made validation most of the training time.
    const bool end_of_epoch =
        (step_ % steps_per_epoch_) == 0 && steps_per_epoch_ >= common.checkpoint_every;
    const bool stopping = cb_.stop && cb_.stop->load();
    const bool out_of_time =
        req_.max_seconds > 0 && elapsed() >= req_.max_seconds && step_ < total_steps_;
    const bool checkpoint = step_ % common.checkpoint_every == 0 || step_ == total_steps_ ||
                            end_of_epoch || out_of_time;
    TrainProgress p;
    p.epoch = int((step_ - 1) / steps_per_epoch_ + 1);
    p.step = step_;
    p.total_steps = total_steps_;
    p.steps_per_epoch = steps_per_epoch_;
    p.loss = running_loss_ / running_count_;
    p.step_loss = last_loss_;
    if (checkpoint) {
      last_val_ = validate_now();
      p.validated = true;
      nlohmann::json rec = validation_record(p.loss);
      running_loss_ = 0.0;
      running_count_ = 0;
      std::vector<std::string> paths;
      if (!have_best_ || last_val_ < best_val_) {
        have_best_ = true;
        best_val_ = last_val_;
        best_step_ = step_;
        paths.push_back(best_checkpoint_path(req_.out));
      }
      final_deferred = fits && !stopping && (step_ == total_steps_ || out_of_time);
      if (!final_deferred) paths.push_back(req_.out);
      save(paths);
      if (final_deferred) {
        final_record = rec;
      } else {
        last_checkpoint_step_ = step_;
        // After the checkpoint: a kill in between leaves the log one record behind the model,
        // never ahead of it, so a resumed run never repeats a step in the log.
        if (writes_files_ && req_.write_metrics) append_line(metrics_path_, rec.dump());
      }
    } else if (stopping) {
      // Saved at once, not validated first: 2048 validation windows of a paper-size RNN take
      // seconds, and a stop is to end within one.
      save({req_.out});
      last_checkpoint_step_ = step_;
    }
    p.val_loss = last_val_;
    p.best_val_loss = best_val_;
    p.frames_per_second = frames_seen_ / std::max(1e-9, elapsed());
    p.eta_seconds = elapsed() / double(step_ - first_step_) * double(total_steps_ - step_);
    if (cb_.on_progress) cb_.on_progress(p);
    if (stopping) {
      result.status = TrainStatus::Interrupted;
      result.message = fmt::format("interrupted at step {}; checkpoint saved to {} (resume from it "
                                   "to continue)", step_, req_.out);
      break;
    }
    if (out_of_time) {
      result.message = fmt::format("the time budget of {:.1f} min ran out at step {} of {}; resume "
                                   "from {} to train on", req_.max_seconds / 60, step_, total_steps_, req_.out);
      log(result.message);
      break;
    }
  }
  // A run that did not finish is not fitted; a resumed run fits again when it ends.
  if (fits && step_ > 0 && result.status == TrainStatus::Finished) {
    fit_and_write(result);
    if (final_deferred && req_.write_metrics) append_line(metrics_path_, final_record.dump());
  } else if (step_ == total_steps_ && last_checkpoint_step_ != step_) {
    save({req_.out});
  }
  if (family_.latent_stats && writes_files_ && step_ > 0) {
    const LatentStats& ls = latent_stats_at(step_);
    log(fmt::format("latent: {} of {} units active (std of μ over {} phrases > 0.01)",
                    ls.active_units, options_.seq_vae.latent, ls.phrases));
  }
  result.steps = step_;
  result.final_loss = last_loss_;
  result.best_val_loss = best_val_;
  result.seconds = elapsed();
  result.frames_per_second = frames_seen_ / std::max(1e-9, elapsed());
  result.best_path = best_checkpoint_path(req_.out);
  return result;
}

// The σ scale and noise time of the model just trained (generate/sigma_fit.h), from rollouts of
// it in memory, in a share of the training's time; then the model file's one final write, with
// them when they were fitted. A stop during the fit writes the model without them.
void TrainingRun::fit_and_write(TrainResult& result) {
  const double trained = elapsed();
  ModelMeta meta = meta_at(step_);
  ModelFile file = model_file(meta);
  SigmaFitOptions o = req_.sampling_fit;
  o.stop = cb_.stop;
  const double training = seconds_before_ + trained;
  if (o.max_seconds <= 0 && o.training_share > 0) o.max_seconds = o.training_share * training;
  log(o.max_seconds > 0
          ? fmt::format("sampling: fitting the σ scale and noise time (at most {:.1f} s, {:.0f} % "
                        "of the training's {:.1f} s)", o.max_seconds, 100 * o.training_share, training)
          : std::string("sampling: fitting the σ scale and noise time"));
  const SigmaFit fit =
      fit_sampling(Model::from_file(file, req_.out, "cpu"), d_.dancer_step, d_.dancer_jerk, o);
  switch (fit.status) {
    case FitStatus::Fitted: {
      meta.sigma_scale = fit.sigma_scale;
      meta.sigma_speed_ratio = fit.speed_ratio;
      meta.noise_seconds = fit.noise_seconds;
      meta.sigma_jerk_ratio = fit.jerk_ratio;
      file.meta = to_json(meta);
      const int times = int(o.noise_times.size());
      log(fmt::format("sampling: σ scale {:.3f} and noise {:.3f} s, at which unprompted takes move "
                      "at {:.2f}x the dancer's speed (aimed at {:.2f}x) and {:.2f}x its jerk "
                      "(fitted in {:.1f} s: {} trials at {} of {} noise times{})",
                      fit.sigma_scale, fit.noise_seconds, fit.speed_ratio, o.target,
                      fit.jerk_ratio, fit.seconds, fit.trials, fit.noise_times_tried, times,
                      fit.noise_times_tried < times ? ", as many as the time allowed" : ""));
      break;
    }
    case FitStatus::OutOfTime:
      log(fmt::format("sampling: not fitted: one trial ({} takes of {:.0f} s) takes about {:.1f} s "
                      "and the fit may take {:.1f} s; generation uses σ scale {:.2f} and noise "
                      "{:.2f} s (a longer run fits them; --fit-share 0 fits without a limit)",
                      o.count, o.seconds, fit.trial_seconds, o.max_seconds, kDefaultSigmaScale,
                      kDefaultNoiseSeconds));
      break;
    case FitStatus::Interrupted:
      result.status = TrainStatus::Interrupted;
      result.message = fmt::format("interrupted while fitting the σ scale at step {}; the model "
                                   "is saved in {} without it (resume from it to fit it)",
                                   step_, req_.out);
      break;
  }
  write_model_file(req_.out, file);  // fits only where this rank writes files
  last_checkpoint_step_ = step_;
  result.sampling_fit_seconds = elapsed() - trained;
}

TrainResult interrupted_before_training() {
  TrainResult r;
  r.status = TrainStatus::Interrupted;
  r.message = "interrupted while preparing the data, before training began (nothing written)";
  return r;
}

}  // namespace

// A function of the step alone, so that --resume carries on along the same curve.
double scheduled_lr(const ModelOptions& o, long long step, long long total_steps) {
  return family_training(o.family).lr_at(o, step, total_steps);
}

TrainResult train_model(const TrainRequest& req, const TrainCallbacks& cb) {
  const Log log = [&](const std::string& s) { if (cb.on_log) cb.on_log(s); };
  check_train_request(req);
  // Each step's freed tensors stay in the heap for the next (train/heap_reuse.h: 14 paper-VAE
  // steps took 24.0 s re-faulting them, 14.7 s without).
  HeapReuse keep_freed_memory;
  ResumedRun resumed;
  ModelOptions options = options_to_train(req, resumed, log);
  const torch::Device device = pick_device(req.device);
  // Reading and preparing the takes can take seconds: a stop meanwhile ends the run before
  // anything is written.
  const auto stopped = [&] { return cb.stop && cb.stop->load(); };
  std::optional<TrainingData> data = prepare_training_data(req, options, resumed, cb, device, log);
  if (!data || stopped()) return interrupted_before_training();
  const DistributedOptions& dist = req.distributed;
  const int64_t n_train = data->train_starts.size(0);
  if (dist.enabled() && n_train / dist.world_size < 1)
    throw_bad_argument(fmt::format("train: {} training windows cannot be shared by {} ranks",
                                   n_train, dist.world_size));
  const int64_t model_dims = data->setup.model_dims;
  ThreadChoice threads = pick_threads(req, options, int(model_dims), device, log);
  Learner learner = build_learner(req, options, model_dims, resumed, device, log);
  if (stopped()) return interrupted_before_training();
  TrainingRun run(req, cb, std::move(options), std::move(*data), std::move(learner),
                  std::move(threads), device, resumed);
  return run.run();
}

}  // namespace choreo

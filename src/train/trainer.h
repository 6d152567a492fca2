// Training as a library call: the CLI (`choreo train`) and the studio (a background thread) both
// call train_model(). Torch-free header.
//
//   TrainRequest req;
//   req.options = preset_options(Family::PoseAe, "quick");
//   req.data = {"takes/"};
//   req.out = "dancer.choreo";
//   std::atomic<bool> stop{false};
//   TrainCallbacks cb;
//   cb.stop = &stop;                      // set it from another thread: saves and returns
//   cb.on_progress = [](const TrainProgress& p) { ... };
//   TrainResult r = train_model(req, cb);
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "generate/sigma_fit.h"
#include "models/options.h"
#include "motion/io.h"
#include "train/distributed_options.h"

namespace choreo {

struct TrainRequest {
  ModelOptions options;
  std::vector<std::string> data;  // files or directories (expand_motion_paths)
  ReadOptions read;
  std::string out;                // the model file; also the latest checkpoint
  std::string resume;             // a model file to continue from ("" = fresh start)
  std::string device;             // "" = CUDA when available, else CPU
  int threads = 0;                // 0 = the thread policy (train/thread_policy.h); N >= 1 = N
  bool serving = false;           // the studio trains while it answers requests: keep a core
  bool write_metrics = true;      // OUT.metrics.jsonl, one JSON object per validation
  // A time budget: after this many seconds of this run the step in progress ends with a
  // checkpoint and the run finishes early (result.message says so; --resume continues).
  // 0 = none. Not for distributed runs, whose ranks must stop at the same step.
  double max_seconds = 0.0;
  // How an RNN's σ scale and noise time are fitted when it is trained (generate/sigma_fit.h):
  // tests shorten it for their tiny models.
  SigmaFitOptions sampling_fit;
  // Data-parallel run (docs/distributed.md): world_size > 1 joins a c10d/Gloo group; each rank
  // trains on its shard with the per-rank batch, rank 0 alone writes files.
  DistributedOptions distributed;
};

struct TrainProgress {
  int epoch = 0;               // 1-based
  long long step = 0;          // optimizer steps done
  long long total_steps = 0;
  long long steps_per_epoch = 0;
  double loss = 0.0;           // running mean of the training loss since the last validation
  double step_loss = 0.0;      // the loss of this step's batch
  double val_loss = -1.0;      // last validation loss; < 0 before the first validation
  double best_val_loss = -1.0;
  double frames_per_second = 0.0;
  double eta_seconds = 0.0;
  bool validated = false;      // true on the report that follows a validation
};

struct TrainCallbacks {
  std::function<void(const TrainProgress&)> on_progress;  // after every step
  std::function<void(const std::string&)> on_log;        // one-line messages
  std::atomic<bool>* stop = nullptr;                      // checked every step
};

enum class TrainStatus { Finished, Interrupted, Diverged };

struct TrainResult {
  TrainStatus status = TrainStatus::Finished;
  long long steps = 0;
  double final_loss = 0.0;
  double best_val_loss = -1.0;
  double seconds = 0.0;
  double frames_per_second = 0.0;
  double sampling_fit_seconds = 0.0;  // of `seconds`, the RNN's σ fit after training
  long long train_frames = 0;  // frames in the training split
  std::string message;         // why it stopped when not Finished
  std::string best_path;       // the checkpoint at the best validation loss
};

// Throws choreo::Error for unreadable data, bad options or an unusable --resume file.
TrainResult train_model(const TrainRequest& request, const TrainCallbacks& callbacks = {});

// The learning rate of the step after `step` of total_steps: the family's lr, or for a VAE with
// lr_end < 1 a half cosine from lr at the first step down to lr * lr_end at the last.
double scheduled_lr(const ModelOptions& options, long long step, long long total_steps);

// "m.choreo" -> "m.best.choreo" (the checkpoint at the best validation loss).
std::string best_checkpoint_path(const std::string& out);

}  // namespace choreo

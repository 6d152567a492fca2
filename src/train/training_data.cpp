// Stages 1 and 2 of training (train/trainer.cpp): what to train, and the data prepared once.
#include "train/training_data.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "motion/error.h"
#include "preprocess/axes.h"
#include "preprocess/facing.h"

namespace choreo {

namespace {

using Log = std::function<void(const std::string&)>;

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


Corpus load_training_corpus(const TrainRequest& req, ModelOptions& options,
                            const std::optional<PipelineState>& fitted, const TrainCallbacks& cb,
                            const Log& log) {
  PipelineOptions popt;
  // A travelling RNN learns where the dancer goes, so its frames keep their place in the room.
  popt.center = options.common.center && !(options.family == Family::Rnn && options.rnn.travel);
  if (!popt.center) options.common.center = false;
  popt.normalize = options.common.normalize;
  popt.remove_orientation = options.common.remove_orientation;
  try {
    return load_corpus(req.data, req.read, popt, fitted ? &*fitted : nullptr, cb.stop);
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
    return load_corpus(req.data, req.read, popt, nullptr, cb.stop);
  }
}

// The middle 128 training frames (or fewer) of the longest take: where unprompted generation
// starts. Returns the row of its first frame.
long long keep_seed_frames(TrainingData& d, double val_split) {
  const Corpus& c = d.corpus;
  size_t longest = 0;
  for (size_t i = 0; i < c.frames_per_take.size(); ++i)
    if (c.frames_per_take[i] > c.frames_per_take[longest]) longest = i;
  const int have = int(c.frames_per_take[longest] * (1 - val_split));
  const int want = std::min(have, 128);
  const long long first = c.offsets[longest] + (have - want) / 2;
  d.seed_frames.assign(c.data.begin() + first * c.dims, c.data.begin() + (first + want) * c.dims);
  d.seed_rows = want;
  return first;
}

// A travelling RNN's centre steps beside the pose; it keeps the point and the gain it was first
// trained with.
std::vector<float> travel_steps(TrainingData& d, const ResumedRun& resumed, long long first_seed,
                                const Log& log) {
  const bool kept = resumed.active && resumed.meta.travels();
  // The frames' centre (preprocess/pipeline.h, travel_steps, says why not another point).
  d.travel_at = kept ? resumed.meta.travel_point : -1;
  std::vector<float> travel = corpus_travel_steps(d.corpus, d.travel_at);
  d.travel_gain = kept ? resumed.meta.travel_gain : fit_step_gain(d.corpus, travel);
  d.travel_max = kept ? resumed.meta.travel_max_step : longest_step(travel);
  d.seed_steps.assign(travel.begin() + first_seed * 2, travel.begin() + (first_seed + d.seed_rows) * 2);
  log(fmt::format("travel: the frames' centre steps proposed beside the pose, at gain {:.3g}",
                  *d.travel_gain));
  return travel;
}

// Mirror images of the windows where the points pair left with right and the network reads
// coordinates.
void set_up_mirror(TrainingData& d, ModelOptions& options, const Log& log) {
  const std::vector<int> partners = mirror_partners(d.corpus.like);
  if (partners.empty() || d.setup.model_dims != d.corpus.dims) {
    log(partners.empty() ? "warning: no Left/Right point names to pair: training without mirror images"
                         : "warning: mirror images need point coordinates alone, not PCA codes or centre steps: training without them");
    options.common.mirror = d.setup.options.common.mirror = false;
    return;
  }
  enable_mirror(d.setup, partners);
  const long long pairs =
      std::count_if(partners.begin(), partners.end(), [i = 0](int p) mutable { return p > i++; });
  log(fmt::format("mirror: half the windows reflected left for right ({} pairs of points)", pairs));
}

}  // namespace

void check_train_request(const TrainRequest& req) {
  if (req.out.empty()) throw_bad_argument("train: out (the model file to write) is required");
  if (req.data.empty()) throw_bad_argument("train: data needs at least one file or directory");
  if (req.threads < 0)
    throw_bad_argument(fmt::format("threads must be >= 1 (or 0 for the automatic choice), got {}",
                                   req.threads));
  if (!(req.max_seconds >= 0 && std::isfinite(req.max_seconds)))
    throw_bad_argument(fmt::format("the time budget must be a finite number of seconds >= 0 (0 = none), got {}",
                                   req.max_seconds));
  if (req.max_seconds > 0 && req.distributed.enabled())
    throw_bad_argument("a time budget cannot be used in distributed training (every rank must "
                       "stop at the same step): give --steps instead");
}

ModelOptions options_to_train(const TrainRequest& req, ResumedRun& resumed,
                              const std::function<void(const std::string&)>& log) {
  ModelOptions options = req.options;
  if (!req.resume.empty()) {
    resumed.active = true;
    resumed.file = read_model_file(req.resume);
    resumed.meta = model_meta_from_json(resumed.file.meta, req.resume);
    // Only the length of the run may change on resume; the architecture comes from the file.
    options = resumed.meta.options;
    options.common.steps = req.options.common.steps;
    options.common.epochs = req.options.common.epochs;
    options.common.checkpoint_every = req.options.common.checkpoint_every;
    if (resumed.file.optimizer.empty())
      throw_bad_input(req.resume, "cannot resume: the file holds no optimizer state");
  }
  validate(options);
  if (const char* clash = travel_clash(options); clash && !resumed.active) {
    log(fmt::format("warning: {}: training without --travel-velocity (generated takes dance on the spot)", clash));
    options.rnn.travel_velocity = false;
  }
  return options;
}

// Null when a stop came while the takes were read (nothing is written then).
std::optional<TrainingData> prepare_training_data(const TrainRequest& req, ModelOptions& options,
                                                  const ResumedRun& resumed, const TrainCallbacks& cb,
                                                  const torch::Device& device,
                                                  const std::function<void(const std::string&)>& log) {
  const FamilyTraining& family = family_training(options.family);
  std::optional<PipelineState> fitted;
  TrainingData d;
  if (resumed.active) {
    fitted = resumed.meta.pipeline;
    d.pca = resumed.meta.pca;
  }
  d.corpus = load_training_corpus(req, options, fitted, cb, log);
  if (cb.stop && cb.stop->load()) return std::nullopt;
  Corpus& corpus = d.corpus;
  if (resumed.active) {
    const std::string before = resumed.meta.data.value("fingerprint", "");
    if (before != corpus.fingerprint["fingerprint"].get<std::string>())
      log(fmt::format("warning: the data differs from what {} was trained on ({} vs {})",
                      req.resume, corpus.fingerprint["fingerprint"].get<std::string>(), before));
  }
  const double val_split = options.common.val_split;
  d.shape = family.windows(options);
  d.split = split_windows(corpus.frames_per_take, d.shape.length, d.shape.stride, val_split);
  WindowSplit vsplit =
      split_windows(corpus.frames_per_take, d.shape.val_length, d.shape.val_stride, val_split);
  if (d.split.train.empty())
    throw_bad_input(corpus.files.front(),
                    fmt::format("too short to train: no training window of {} frames fits the "
                                "first {:.0f} % of any take", d.shape.length, 100 * (1 - val_split)));
  d.val_windows = thin(vsplit.validation, options.common.max_val_windows);
  WindowSplit frames = split_windows(corpus.frames_per_take, 1, 1, val_split);
  d.train_frames = (long long)frames.train.size();

  d.body = fit_body(corpus.data.data(), corpus.rows, corpus.like, corpus.pipeline.static_points,
                    up_index(corpus.pipeline.up));
  const long long first_seed = keep_seed_frames(d, val_split);
  std::vector<float> travel;
  if (options.family == Family::Rnn && options.rnn.travel_velocity)
    travel = travel_steps(d, resumed, first_seed, log);
  if (family.feeds_itself) {
    // Only a family that feeds itself its own frames needs to be kept in place.
    d.placement = fit_placement(corpus.data.data(), corpus.rows, corpus.points,
                                corpus.pipeline.static_points, corpus.pipeline.up,
                                corpus.pipeline.options.center);
    d.dancer_step = mean_frame_step(corpus.data.data(), corpus.frames_per_take, corpus.dims);
    d.dancer_jerk = mean_frame_jerk(corpus.data.data(), corpus.frames_per_take, corpus.dims);
  }
  if (!d.body.empty())
    log(fmt::format("body: {} bones of fixed length, {} bend ranges, {} rigid stars (generation "
                    "keeps them)", d.body.bones.size(), d.body.bends.size(), d.body.stars.size()));

  // One contiguous tensor (rows, D) on the device; the host copy is released.
  torch::Tensor canonical =
      torch::from_blob(corpus.data.data(), {corpus.rows, corpus.dims}, torch::kFloat32).clone();
  std::vector<float>().swap(corpus.data);
  if (options.family == Family::Rnn && options.rnn.pca > 0 && !d.pca) {
    // Fit on the training frames only: validation stays unseen.
    torch::Tensor rows = canonical.index_select(0, global_starts(frames.train, corpus)).contiguous();
    d.pca = fit_pca(rows.data_ptr<float>(), int(rows.size(0)), corpus.dims, options.rnn.pca);
    log(fmt::format("PCA: {} components keep {:.1f} % of the variance", d.pca->components,
                    100 * d.pca->explained));
  }
  const std::optional<Pca> pca = options.family == Family::Rnn && options.rnn.pca > 0 ? d.pca : std::nullopt;
  d.data = model_space_rows(canonical, pca, d.travel_gain ? travel.data() : nullptr,
                            d.travel_gain.value_or(0.0f)).to(device);
  d.setup.options = options;
  d.setup.pipeline = corpus.pipeline;
  d.setup.dims = corpus.dims;
  d.setup.model_dims = d.data.size(1);
  if (options.common.mirror) set_up_mirror(d, options, log);
  d.train_starts = global_starts(d.split.train, corpus).to(device);
  d.val_starts = global_starts(d.val_windows, corpus).to(device);
  return d;
}

}  // namespace choreo

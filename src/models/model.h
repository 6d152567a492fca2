// choreo::Model: a trained model loaded from its file, behind a torch-free facade. Generation,
// the studio and the CLI use only this header; LibTorch stays in model.cpp (and, for training
// and evaluation inside choreo_ml, models/model_impl.h).
//
// Every forward pass works on *canonical* frames: rows of D = points*3 floats as produced by
// apply_pipeline(model.pipeline(), take) (src/preprocess/pipeline.h). To put results back into
// the room use invert_pipeline(model.pipeline(), data, frames, transforms, model.like()).
//
//   choreo::Model m = choreo::Model::load("dancer.choreo");
//   if (m.family() == choreo::Family::PoseAe) {
//     std::vector<float> z = m.encode(frames.data(), rows);   // (rows, D) -> (rows, latent)
//     std::vector<float> back = m.decode(z.data(), rows);     // (rows, latent) -> (rows, D)
//   }
//
// All methods are const and take no global state; a Model may be used from one thread at a
// time (guard it with a mutex when shared).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "models/model_file.h"
#include "models/options.h"
#include "motion/motion.h"
#include "preprocess/body.h"
#include "preprocess/pca.h"
#include "preprocess/pipeline.h"

namespace choreo {

// The mixture the LSTM+MDN proposes for the next `predict` frames, in canonical space.
struct MixtureProposal {
  int mixtures = 0;                // K
  int frames = 0;                  // n (the model's predict)
  int dims = 0;                    // D = points * 3 (canonical, PCA already inverted)
  std::vector<float> weights;      // K, sums to 1
  std::vector<float> means;        // K * n * D
  // K (one σ per component) or K * n * D (per-dimension σ). With PCA the σ are in PCA space
  // (the model's own space) and only meaningful relative to each other.
  std::vector<float> sigmas;
};

// How Model::rollout samples the mixture. "temperature" has one meaning in choreo: the softmax
// temperature of the component pick; the Gaussian's σ is scaled by sigma_scale.
struct RolloutOptions {
  int frames = 100;          // new frames per take
  int count = 1;             // B takes continued together (one batch) from the same seed
  // Component pick: weights ∝ exp(logit / temperature); 0 = always the most likely component,
  // 1 = the model's own mixture weights.
  float temperature = 1.0f;
  float sigma_scale = 1.0f;  // multiplies the picked Gaussian's σ; 0 = its mean
  // sigma_scale for these points only (a body region, `choreo live`'s /choreo/joints); every
  // other point, and a travelling RNN's steps, at rest_sigma_scale. Empty: every point. A PCA
  // model's dimensions are not points: it refuses a region.
  std::vector<int> sigma_points;
  float rest_sigma_scale = 1.0f;
  bool mean = false;         // the most likely component's mean, no randomness at all
  // Correlation in [0, 1) of the sampling noise from one frame to the next (MdnSampling in
  // models/rnn_sampler.h); 0 draws every frame afresh.
  float smoothness = 0.0f;
  uint64_t seed = 0;         // take b draws from a generator seeded with seed + b
  // false: every proposal re-reads the last `lookback` frames from a zero state (the paper's
  // sliding window); true: carry the LSTM state forward, one step per frame (fast).
  bool stateful = false;
  // Put every proposed frame back onto the stored body and floor placement before it is kept
  // and fed back (a no-op for a model that stores neither).
  bool keep_body = false;
  // With keep_body: also turn bones back into the stored joints' ranges (a no-op for a model
  // file without them).
  bool keep_joints = false;
  // A travelling RNN: each proposed centre step loses its mean over about this many seconds
  // before it is kept and fed back (StepFilter in preprocess/pipeline.h); 0 keeps them as
  // proposed. Read at the start and by set_sampling (a new value starts the mean afresh).
  float drift_seconds = 0.0f;
};

class Model;

// An RNN rollout that goes on: it keeps its sampler (a copy of the network's weights), the LSTM
// state, the random generators and the correlated noise between calls, so a stream can ask for
// one frame at a time at the cost of that frame alone, and a sampling change applies to the
// next frame made. Model::rollout is one call of it: a rollout's frames are the same however
// they are asked for (one call of 100, or 100 of one). Made by Model::start_rollout; uses the
// model's metadata (PCA, body), so it must not outlive the Model. One thread at a time.
class RnnRollout {
 public:
  RnnRollout(RnnRollout&&) noexcept;
  RnnRollout& operator=(RnnRollout&&) noexcept;
  ~RnnRollout();

  // The next `frames` frames of every take: (count, frames, D) canonical. A travelling RNN
  // (ModelMeta::travels) also proposes how far each frame's centre moves: into `steps`,
  // (count, frames, 2) canonical as travel_steps (preprocess/pipeline.h) gives them; empty for
  // every other model.
  std::vector<float> next(int frames, std::vector<float>* steps = nullptr);
  // From the next proposal on (the next frame for a model that proposes one frame at a time;
  // frames already proposed in a block of `predict` are kept). Only the sampling fields of
  // `options` are read: temperature, sigma_scale, mean, smoothness, keep_body,
  // keep_joints, drift_seconds.
  void set_sampling(const RolloutOptions& options);
  // Take b's generator becomes seed + b and the noise starts afresh: from the same frames, the
  // same seed replays the same frames.
  void reseed(uint64_t seed);
  // Continue from `seed` (seed_rows, D canonical, the same for every take; a travelling RNN's
  // seed_steps (seed_rows, 2), standing still where null) instead of the frames made so far:
  // the LSTM re-reads it; the generators and the noise go on.
  void restart(const float* seed, int seed_rows, const float* seed_steps = nullptr);
  // Takes back the last `frames` frames next() handed out, as if they had not been made; the
  // next frame is drawn again from the mixture the first of them came from, with the sampling
  // of the moment and no LSTM step (a live stream dropping frames queued with old controls).
  // The generators and the noise go on. False, changing nothing, when it cannot: more frames
  // than the last 64 proposals, or frames that do not end on a proposal (predict > 1).
  bool rewind(int frames);

 private:
  friend class Model;
  struct Impl;  // models/model.cpp (LibTorch)
  explicit RnnRollout(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class Model {
 public:
  // Throws choreo::Error naming the file (bad magic, truncated, newer version, bad metadata).
  // device: "" = CUDA when available, else CPU; or "cpu" / "cuda".
  static Model load(const std::string& path, const std::string& device = "");
  // The same from a model held in memory (the trainer's, before it is written); `name` stands
  // for the file in messages.
  static Model from_file(const ModelFile& file, const std::string& name,
                         const std::string& device = "");

  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;
  ~Model();

  Family family() const;
  const ModelOptions& options() const;
  const ModelMeta& meta() const;             // the file's metadata, typed
  const PipelineState& pipeline() const;
  const std::optional<Pca>& pca() const;     // RNN trained with --pca
  // The dancer's bone lengths in canonical units, fitted on the training data; generation puts
  // every frame back onto it. Empty for models written before choreo 0.3 (and for stick figures
  // without rigid bones).
  const BodyModel& body() const;
  // The training recipe that made the model: "v2" (skeleton-aware generation, ELBO VAE, robust
  // RNN training, augmented pose AE) or "v1" for files written before it.
  std::string recipe() const;
  // An RNN's own σ scale, fitted when it was trained (generate/sigma_fit.h); unset for other
  // families and for files written before 2026-12-20.
  std::optional<float> fitted_sigma_scale() const;
  // ... and its noise time (RnnGenerateOptions::noise_seconds), fitted with it since 2026-12-22.
  std::optional<float> fitted_noise_seconds() const;
  // A zero-frame Motion with the training data's names, edges, skeleton, fps, up and unit:
  // the `like` argument of invert_pipeline.
  const Motion& like() const;
  int points() const;
  int dims() const;  // points * 3

  // --- LSTM+MDN (family() == Rnn) ---
  int lookback() const;  // m
  int predict() const;   // n
  // The proposal for the n frames after `context` (rows, D); uses the last min(rows, lookback)
  // rows (all rows when the model was trained teacher-forced and rows > lookback).
  MixtureProposal propose(const float* context, int rows) const;
  // The one RNN rollout: continues `seed` (seed_rows, D canonical) by options.frames new frames
  // for each of options.count takes; returns (count, frames, D) canonical. A travelling RNN
  // reads the seed's centre steps too (seed_steps (seed_rows, 2) canonical; null: standing
  // still) and writes the takes' own into `steps` (RnnRollout::next). Throws for a model that
  // is not an RNN, an empty seed, frames < 0 or count < 1.
  std::vector<float> rollout(const float* seed, int seed_rows, const RolloutOptions& options,
                             const float* seed_steps = nullptr,
                             std::vector<float>* steps = nullptr) const;
  // The same rollout, continued call by call (see RnnRollout); options.frames is not read.
  // Throws as rollout does.
  RnnRollout start_rollout(const float* seed, int seed_rows, const RolloutOptions& options,
                           const float* seed_steps = nullptr) const;

  // --- pose autoencoder (family() == PoseAe) ---
  int latent() const;  // also the VAE's latent size
  std::vector<float> encode(const float* frames, int rows) const;  // (rows, D) -> (rows, latent)
  std::vector<float> decode(const float* codes, int rows) const;   // (rows, latent) -> (rows, D)

  // --- sequence VAE (family() == SeqVae) ---
  int seq_len() const;  // l
  // (l, D) -> mu (latent) and log σ² (latent); mu refined on the phrase where the model says
  // so (SeqVaeOptions::refine_steps).
  void encode_phrase(const float* phrase, std::vector<float>* mu, std::vector<float>* logvar) const;
  // The same for `count` phrases at once, (count, l, D) -> (count, latent) each: one refinement
  // for all of them.
  void encode_phrases(const float* phrases, int count, std::vector<float>* mu,
                      std::vector<float>* logvar) const;
  // (count, latent) -> (count, l, D), decoded in one batch.
  std::vector<float> decode_phrase(const float* z, int count = 1) const;
  // The shortest phrase length >= frames that complete_phrase takes: l, or for the conv-grid
  // arch (convolutional in time, the quick preset) a multiple of its grid step of at least l.
  int phrase_frames(int frames) const;
  // Directed generation: `count` phrases of `frames` (phrase_frames) frames whose decoding
  // matches `target` (frames, D canonical) where `weights` (frames, D; 1 known, 0 free) says so.
  // Each starts from the encoder's reading of `target` moved by sigma times the dancer's latent
  // spread (phrase k's noise seeded with seed + k; sigma 0: all alike), then takes `steps` Adam
  // steps on z against the ELBO of the known part (the free part follows the decoder and the
  // prior). Returns (count, frames, D) canonical, decoded in one batch.
  std::vector<float> complete_phrase(const float* target, const float* weights, int frames,
                                     int count, int steps, float sigma, uint64_t seed) const;

 private:
  struct Impl;  // models/model_impl.h (LibTorch)
  friend struct ModelInternals;
  explicit Model(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace choreo

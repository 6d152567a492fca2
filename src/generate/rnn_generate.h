// LSTM+MDN generation: continue a prompt, or dance from nothing, K takes in one batch, put back
// into the room. Torch-free header: the CLI (`choreo generate`) and the studio (/api/generate)
// call this directly.
//
//   Model rnn = Model::load("dancer.choreo");
//   RnnGenerateOptions o;
//   o.frames = 350; o.count = 4; o.seed = 7;
//   Motion prompt = read_motion("take.bvh");
//   RnnGenerated g = generate_rnn(rnn, &prompt, /*prompt_start=*/200, o);
//   write_motion("take_000.bvh", g.takes[0]);
//
// Conditional: the m = lookback frames [prompt_start, prompt_start + m) of the prompt are the
// context; the takes continue after them, each in the prompt's room. A travelling RNN (one that
// proposes its centre's steps, LstmMdnOptions::travel_velocity) walks on from the last prompt
// frame's place; any other holds that place and its yaw (it sees centred frames and cannot say
// where the dancer travels). Unconditional (prompt null): the context is a window of
// the training data stored in the model file (ModelMeta::seed_frames, chosen by the seed; never
// the training files themselves, which may have moved), else for a file written before choreo
// 0.2 the PCA mean pose, repeated; the takes stand at the origin facing forward. The frames
// come from Model::rollout, the one RNN rollout.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "models/model.h"
#include "motion/motion.h"

namespace choreo {

struct RnnGenerateOptions {
  int frames = 100;             // new frames per take, any length
  int count = 1;                // K takes, generated together in one batch
  // The defaults are what the quality benchmark found to move like the dancer (docs/
  // benchmarks.md, "Quality", "Joints kept" and "A take keeps its component"): a mostly-likely
  // component, the model's own share of its σ, noise that drifts smoothly over a fraction of a
  // second. temperature 1, sigma_scale 1, noise_seconds 0 sample the mixture as trained.
  // Temperature 0.1, not 0.3: a take that hops between the mixture's components jumps between
  // their means, and the travelling Bandai-Namco RNN of training seed 3 trembled (jerk 2.29x
  // real); at 0.1 the same model moved at 1.59x. With the noise time fitted too, every RNN
  // target is met at training seeds 1-3 on both datasets.
  float temperature = 0.1f;     // softmax temperature of the mixture-component pick
  // Multiplies the picked Gaussian's σ. Unset: the model's own, fitted when it was trained so
  // that its rollouts move at kSigmaFitSpeed of the dancer's speed (generate/sigma_fit.h), else
  // kDefaultSigmaScale. One fixed scale did not suit every model: at 0.65 the quick RNNs of
  // training seeds 1 / 2 / 3 moved at 0.55 / 0.80 / 1.05x real speed on Bandai-Namco, and seeds
  // 2 and 3 trembled (jerk 3.1x / 3.8x real).
  std::optional<float> sigma_scale;
  // sigma_scale for these points only (a body region: motion/body_regions.h); every other point
  // moves at the model's own σ scale (as with sigma_scale unset). Empty: every point.
  std::vector<int> sigma_points;
  bool mean = false;            // --mode mean: the most likely component's mean, no noise
  // How long the sampling noise takes to forget itself, in seconds: its frame-to-frame
  // correlation is exp(-1 / (noise_seconds · fps)) (MdnSampling::smoothness). 0 draws every
  // frame afresh, which trembles: each frame's own noise shows as jerk. Shorter trembles more
  // (0.12 s: jerk 2.04x real on Bandai-Namco), longer moves less (0.2 s at σ 0.6: speed 0.47x).
  // Unset: the model's own, fitted with its σ scale when it was trained so that its takes'
  // jerk is the dancer's (generate/sigma_fit.h), else kDefaultNoiseSeconds.
  std::optional<float> noise_seconds;
  uint64_t seed = 0;            // take k uses the generator seeded with seed + k
  // Put every proposed frame back onto the dancer's body (its bone lengths, stored in the
  // model) before it is kept and fed back. false: the network's raw positions (--free-body).
  bool keep_body = true;
  // ... and its joints too (preprocess/body.h): the bones leaving one point turn together where
  // the dancer's do, and every bend stays within the training takes' range (model files written
  // before 2026-12-20 store no joints). false: lengths only (--free-joints).
  bool keep_joints = true;
  // A travelling RNN (--travel-velocity): each proposed step loses its mean over about this
  // many seconds before the figure walks by it and the network reads it back (StepFilter in
  // preprocess/pipeline.h), so that the network's bias neither carries the figure off across the
  // room nor tells the network it is running; 0 keeps the drift (no step is ever longer than
  // the dancer's longest).
  float drift_seconds = 1.0f;
  // One LSTM step per frame carrying the state (fast), or re-read the last m frames from a zero
  // state per proposal (as sliding-window training saw them). Unset: the model's training mode
  // decides (teacher-forced -> stateful, windows -> sliding window).
  std::optional<bool> stateful;
  // Set from another thread (the σ fit's stop): the rollout ends within a block of frames and
  // the takes end where it did (RnnGenerated::interrupted). Null: never looked at.
  const std::atomic<bool>* stop = nullptr;
};

// With the joints kept (below), the quick RNN of training seed 1: 0.75 (with 0.2 s) threw the
// figure into wide kicks (Bandai-Namco fid_k 6.7x real), 0.6 moved too little (speed 0.47x
// real); 0.65 with 0.15 s: Bandai-Namco speed 0.55x, fid_k 0.36x, salsa 0.83x, 2.2x.
inline constexpr float kDefaultSigmaScale = 0.65f;

// The σ scale generation uses: the options', else the model's fitted one, else the default.
float sigma_scale_for(const Model& model, const RnnGenerateOptions& options);

// The noise time of models trained before it was fitted (and fit_sigma_scale's unless told).
inline constexpr float kDefaultNoiseSeconds = 0.15f;
// The noise time generation uses, chosen as the σ scale is.
float noise_seconds_for(const Model& model, const RnnGenerateOptions& options);

struct RnnGenerated {
  std::vector<Motion> takes;   // count takes of `frames` frames: the model's names, edges, fps
  std::string context;         // what the takes continue: "prompt", "seed_frames", "mean pose"
  int context_frames = 0;
  bool stateful = false;
  float sigma_scale = 0.0f;    // the σ scale used (sigma_scale_for)
  float noise_seconds = 0.0f;  // the noise time used (noise_seconds_for)
  bool interrupted = false;    // options.stop was set: the takes are shorter than asked
};

// The sampling controls' ranges (generate/sampling_controls.h): temperature, sigma_scale,
// noise_seconds, drift_seconds. Throws choreo::Error (BadArgument); a caller runs it before the
// model loads, generate_rnn and RnnStream run it again.
void check_sampling_controls(const RnnGenerateOptions& options);

// Throws choreo::Error: a model that is not an RNN (BadArgument, "...needs a rnn model..."),
// a prompt whose points differ from the model's or shorter than prompt_start + lookback
// (BadArgument, naming both), frames < 1, count < 1, a control check_sampling_controls refuses.
RnnGenerated generate_rnn(const Model& model, const Motion* prompt, int prompt_start,
                          const RnnGenerateOptions& options);

// The same generation as a stream of one take, for `choreo live`: it keeps its rollout
// (RnnRollout in models/model.h: the sampler, the LSTM state and the noise) between calls, so
// each call costs only the frames it makes, and a change of the sampling options or the seed
// applies to the next frame. Its frames are generate_rnn's for the same model, prompt and
// options (count 1), however they are asked for.
//
//   RnnStream stream(model, &prompt, /*prompt_start=*/200, o);
//   Motion a = stream.next(1), b = stream.next(1);   // frames 1 and 2 of generate_rnn's take
//   o.sigma_scale = 1.5f; stream.set_options(o);      // frame 3 on
//
// Holds a reference to `model`: it must outlive the stream.
class RnnStream {
 public:
  // Throws as generate_rnn does; options.frames and options.count are not read.
  RnnStream(const Model& model, const Motion* prompt, int prompt_start,
            const RnnGenerateOptions& options);
  RnnStream(RnnStream&&) noexcept;
  ~RnnStream();

  // The next `frames` (>= 1) frames, in the context's room.
  Motion next(int frames);
  // temperature, sigma_scale, mean, noise_seconds and keep_body from the next frame on
  // (validated as generate_rnn validates them); a different seed reseeds (RnnRollout::reseed).
  void set_options(const RnnGenerateOptions& options);
  // Continue from the last lookback frames of `context` (in the room; fewer when it has fewer,
  // at least one) instead of the frames made so far: a performer's pose, or the frames a live
  // stream actually played. The takes stand in its last frame's room from then on, unless
  // keep_room (a partner dancing a performer's moves where it stands).
  void restart(const Motion& context, bool keep_room = false);
  // Takes back the last `frames` frames next() made (RnnRollout::rewind): false, changing
  // nothing, when it cannot; restart() from the frames kept then does what it would.
  bool rewind(int frames);
  const std::string& context() const;  // as RnnGenerated::context; "restart" after restart()

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// require_same_points (motion/motion.h) against the model's points: "the prompt has 43 points,
// the model has 15". Used by every generation entry point.
void require_model_points(const Model& model, const Motion& take, const std::string& what);
// The take is at the model's frame rate (within 1 %): a take at another one would be continued
// or varied too fast or too slow (salsa's 120 fps BVH with a model trained at 30 fps: 4x too
// slow), and its frame numbers (--start, gaps) are the take's own, so it is not resampled behind
// the user's back: "the prompt is at 120 fps, the model dances at 30 fps: resample ... first".
void require_model_fps(const Model& model, const Motion& take, const std::string& what);

}  // namespace choreo

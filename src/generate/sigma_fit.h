// An RNN's own σ scale: the scale at which its unprompted rollouts move at the dancer's speed,
// searched once when it is trained and stored in the model file (meta "sampling"). The trained
// σ of the mixture differs from one training run to the next: at one fixed scale (0.65) the
// quick RNNs of training seeds 1 / 2 / 3 moved at 0.55 / 0.80 / 1.05x the held-out takes' speed
// on Bandai-Namco, and the livelier two trembled (jerk 3.1x / 3.8x); the scale that brought each
// to about 0.6x met every Bandai-Namco target at all three (docs/benchmarks.md, "Joints kept").
//
// The noise time (RnnGenerateOptions::noise_seconds) is fitted with it: how fast the figure
// moves is the σ scale's, how smoothly the noise's. One time did not suit both dancers: at
// 0.15 s the salsa figures moved more smoothly than their dancers (jerk 0.51-0.63x) while a
// Bandai-Namco one trembled (2.29x). fit_sampling tries each of a few times, fits the σ scale
// at each, and keeps the one whose takes' jerk is nearest the dancer's.
//
// Each trial is four 60-s rollouts, as long as a paper-size RNN's training step or more, so the
// search takes as few as it can (a secant search from the scale the nearest time fitted), and a
// fit given a time budget (max_seconds: the trainer gives it a share of the training's time)
// tries the times nearest the default first and only the trials that fit in it; a stop flag
// ends it within a second of frames. Torch-free header.
//
//   const double step = mean_frame_step(canonical.data(), frames_per_take, D);
//   const double jerk = mean_frame_jerk(canonical.data(), frames_per_take, D);
//   SigmaFit fit = fit_sampling(model, step, jerk);   // fit.sigma_scale, fit.noise_seconds
#pragma once

#include <atomic>
#include <vector>

#include "generate/rnn_generate.h"
#include "models/model.h"

namespace choreo {

// Generated speed over the dancer's (both centred, canonical): the dancer's own. The scales
// that had met every Bandai-Namco target by hand, 0.65 for training seed 1 and 0.43 for seed 2,
// move those RNNs' takes at 1.03x and 1.04x of it.
inline constexpr double kSigmaFitSpeed = 1.0;

// The noise times fit_sampling tries, in seconds.
inline const std::vector<float> kFitNoiseSeconds = {0.05f, 0.075f, 0.1f, 0.15f, 0.2f, 0.3f, 0.45f};

struct SigmaFitOptions {
  double target = kSigmaFitSpeed;  // generated speed / the dancer's
  int count = 4;                   // unprompted takes per trial, seeds 0..count-1
  // Seconds per take, the first `settle_seconds` not measured. A minute, as long as the takes
  // people generate: a rollout grows jerkier as it goes (a quick Bandai-Namco RNN's takes: 1.04x
  // the held-out jerk over seconds 5-20, 1.38x over seconds 40-60), and a fit over 20 s chose a
  // noise time that trembled at a minute.
  double seconds = 60.0;
  double settle_seconds = 5.0;
  int rounds = 7;                  // trials after the first per noise time, at most
  float low = 0.1f, high = 1.5f;   // the σ scales searched
  // A scale whose speed is within this share of the target ends the search at its time (the
  // bisection this search replaced stopped 2 % apart in log σ after its 7 rounds).
  double tolerance = 0.02;
  float noise_seconds = kDefaultNoiseSeconds;  // the noise time fit_sigma_scale's rollouts use
  std::vector<float> noise_times = kFitNoiseSeconds;  // the times fit_sampling tries
  // Seconds the whole fit may take (0: no limit): a trial starts only when the trials so far say
  // it ends in time, and the times nearest kDefaultNoiseSeconds are tried first.
  double max_seconds = 0.0;
  // train_model's budget for the fit: this share of the run's training seconds (0: no limit).
  // A model trained for a few steps is not fitted as if it were finished (its first trial would
  // cost more than the training did); it generates at the defaults.
  double training_share = 0.1;
  // Set from another thread (Ctrl-C, the studio's stop): the fit ends within about a second of
  // rollout frames and reports FitStatus::Interrupted.
  const std::atomic<bool>* stop = nullptr;
};

enum class FitStatus {
  Fitted,       // sigma_scale and noise_seconds are the fit's
  OutOfTime,    // not one trial fitted in max_seconds: nothing fitted
  Interrupted,  // the stop flag was set: nothing fitted
};

struct SigmaFit {
  float sigma_scale = 0.0f;
  double speed_ratio = 0.0;  // measured at sigma_scale
  float noise_seconds = 0.0f;
  double jerk_ratio = 0.0;   // generated jerk / the dancer's, at both (0: the jerk not asked for)
  FitStatus status = FitStatus::Fitted;
  int trials = 0;            // rollouts of `count` takes made
  int noise_times_tried = 0;
  double trial_seconds = 0;  // the mean time of one
  double seconds = 0;        // of the whole fit
};

// The mean distance a point moves from one frame to the next, over consecutive frames of each
// take (frames: rows x dims canonical, takes of frames_per_take rows in order).
double mean_frame_step(const float* frames, const std::vector<int>& frames_per_take, int dims);
// The mean size of a point's jerk, its third difference over four consecutive frames of a take,
// per frame³ (same layout).
double mean_frame_jerk(const float* frames, const std::vector<int>& frames_per_take, int dims);

// Throws choreo::Error (BadArgument) for a model that is not an RNN or a dancer_step <= 0.
// dancer_step: mean_frame_step of the training frames, canonical. The σ scale at
// options.noise_seconds; jerk_ratio stays 0.
SigmaFit fit_sigma_scale(const Model& model, double dancer_step, const SigmaFitOptions& options = {});

// The σ scale and the noise time: of options.noise_times, the time whose fitted σ scale moves
// the takes at a jerk over the dancer's (dancer_jerk: mean_frame_jerk of the training frames,
// canonical) nearest 1 as a ratio (|log|). Of the times at which the fitted scale reaches the
// target speed (within 10 %), the jerk decides; if none does, the one nearest the speed. With
// max_seconds, of the times tried in it. Throws as fit_sigma_scale does, and for
// dancer_jerk <= 0 or no noise time.
SigmaFit fit_sampling(const Model& model, double dancer_step, double dancer_jerk,
                      const SigmaFitOptions& options = {});

}  // namespace choreo

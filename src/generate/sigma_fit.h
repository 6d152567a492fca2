// An RNN's own σ scale: the scale at which its unprompted rollouts move at the dancer's speed,
// searched once when it is trained and stored in the model file (meta "sampling"). The trained
// σ of the mixture differs from one training run to the next: at one fixed scale (0.65) the
// quick RNNs of training seeds 1 / 2 / 3 moved at 0.55 / 0.80 / 1.05x the held-out takes' speed
// on Bandai-Namco, and the livelier two trembled (jerk 3.1x / 3.8x); the scale that brought each
// to about 0.6x met every Bandai-Namco target at all three (docs/benchmarks.md, "Joints kept").
// The search takes 1-2 s for a quick RNN. Torch-free header.
//
//   const double dancer = mean_frame_step(canonical.data(), frames_per_take, D);
//   SigmaFit fit = fit_sigma_scale(model, dancer);   // fit.sigma_scale, fit.speed_ratio
#pragma once

#include <vector>

#include "models/model.h"

namespace choreo {

// Generated speed over the dancer's (both centred, canonical): the dancer's own. The scales
// that had met every Bandai-Namco target by hand, 0.65 for training seed 1 and 0.43 for seed 2,
// move those RNNs' takes at 1.03x and 1.04x of it.
inline constexpr double kSigmaFitSpeed = 1.0;

struct SigmaFitOptions {
  double target = kSigmaFitSpeed;  // generated speed / the dancer's
  int count = 4;                   // unprompted takes per trial, seeds 0..count-1
  int frames = 600;                // per take; the first `settle` are not measured
  int settle = 150;
  int rounds = 7;                  // bisection rounds over log σ scale in [low, high]
  float low = 0.1f, high = 1.5f;
};

struct SigmaFit {
  float sigma_scale = 0.0f;
  double speed_ratio = 0.0;  // measured at sigma_scale
};

// The mean distance a point moves from one frame to the next, over consecutive frames of each
// take (frames: rows x dims canonical, takes of frames_per_take rows in order).
double mean_frame_step(const float* frames, const std::vector<int>& frames_per_take, int dims);

// Throws choreo::Error (BadArgument) for a model that is not an RNN or a dancer_step <= 0.
// dancer_step: mean_frame_step of the training frames, canonical.
SigmaFit fit_sigma_scale(const Model& model, double dancer_step, const SigmaFitOptions& options = {});

}  // namespace choreo

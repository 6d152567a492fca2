// Directed generation: a take comes back with its gaps made anew by a model, so that the dance
// flows from the frames before each gap into the frames after it, through any keys, along a
// floor path, and (with a body region) only for some joints while the rest stays the input's.
// Everything outside the gaps, and every joint outside the region, is the input's own, exactly.
// Torch-free header: the CLI (`choreo fill`, `choreo vary --joints`) and the studio call it.
//
//   Model vae = Model::load("dancer.vae.choreo");
//   FillRequest r;
//   r.gaps = {parse_gap("120:180", take.fps)};
//   validate_fill_request(r, take);                          // edit/fill_request.h
//   FillOptions o; o.count = 3; o.seed = 1;
//   std::vector<Motion> takes = fill_motion(vae, take, r, o); // 3 choices
//
// Each family by its own method, then one finish (edit/stitch.h) for all of them:
//   seq-vae  the stretch around the gap is read by the encoder (the gap drawn straight), then
//            its latent is moved by Adam so that the decoder reproduces what is known (the frames
//            around the gap, the joints outside the region, the keys) while the ELBO's prior
//            shapes the rest. The quick preset's conv-grid VAE decodes the whole stretch as one
//            phrase (its grid is convolutional in time); other VAEs go window by window.
//            Choices start from the encoder's reading moved by `sigma` (seed + k).
//   rnn      the frames before the gap are the prompt; `candidates` rollouts are made for each
//            stretch between the gap's edges and its whole-body keys, and the one that needs the
//            smallest correction to meet what comes next (position and velocity, the keys, the
//            joints outside the region) is kept. Take k's rollouts are seeded from
//            (seed + k) * candidates.
//   pose-ae  a walk through the latent space from the pose before the gap to the pose after it
//            (the studio's latent seam), for comparison.
// The finish: the proposal meets both edges in position and velocity (stitch_edges), bones are
// as long as the input's around the gap, a region hangs from the input's body, the centre follows
// the path, joint keys are reached by FABRIK, and whole-body keys keep the input's pose.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "edit/fill_request.h"
#include "edit/stitch.h"
#include "generate/rnn_generate.h"
#include "models/model.h"
#include "motion/motion.h"

namespace choreo {

struct FillOptions {
  int count = 1;        // takes to choose from
  uint64_t seed = 0;
  // rnn: rollouts tried per take and stretch; the one that meets the known frames best is kept.
  int candidates = 16;
  // seq-vae: Adam steps on the latent, and how far the choices' starting points spread (in the
  // dancer's latent standard deviations; 0 makes every choice the same). More steps match the
  // known frames closer and move more inside the gap: on held-out salsa's 30- and 60-frame gaps
  // (choreo-fill-bench at σ 0 without the straight line) 0 steps moved at 0.25-0.48x the real
  // speed, 20 at 0.8x, 200 at 1.35-1.78x with 1.25x linear interpolation's error.
  int steps = 30;
  float sigma = 0.5f;
  // How much the gap's straight line (each point from the frame before the gap to the frame
  // after it) counts beside what is known: the VAE is asked to match it with this weight (1 =
  // as much as a known frame), the RNN's rollouts are ranked by their distance from it times
  // this. 0 leaves the gap to the model alone. At 0.25, on held-out takes (docs/benchmarks.md,
  // "Fill"), the VAE's error is 0.95-1.11x the straight line's, where at 0 a Bandai-Namco style
  // the model never saw (standing) had it kick through 30-frame gaps (1.76x, 4.7x the real speed).
  float straight = 0.25f;
  // The rollouts' sampling (frames and count are the fill's own). An unset sigma_scale is
  // kFillSigmaShare of the model's own: a fill is steered toward what comes after it, and the
  // free rollouts' full noise carried it off (held-out salsa, 60-frame gaps: at the fitted 1.5,
  // 1.57x linear interpolation's error, speed 1.2x; at 0.4, 1.16x, speed 0.8x, and the largest
  // acceleration near an edge 1.19x the take's 95th percentile).
  RnnGenerateOptions rnn;
};

inline constexpr float kFillSigmaShare = 0.25f;

// Throws choreo::Error (BadArgument): a model whose points differ from the take's (naming both),
// a take at another frame rate than the model's (resample it: `choreo convert --fps`),
// a family that cannot fill, a request validate_fill_request rejects, count or candidates < 1,
// steps < 0, a sigma outside kSigma, an RNN asked to fill a gap that starts the take (it
// needs a frame before the gap to continue; a seq-vae model can).
std::vector<Motion> fill_motion(const Model& model, const Motion& source, FillRequest request,
                                const FillOptions& options);

// The same gaps drawn without a model: each point's straight line (linear) or a smoothstep
// cross-fade between the frames around the gap, through whole-body keys, with joint keys reached
// and the path followed as a fill does. The baselines of the fill benchmark.
Motion interpolate_motion(const Motion& source, FillRequest request, Interpolation kind);

}  // namespace choreo

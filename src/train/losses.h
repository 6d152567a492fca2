// What every family's losses build on (train/families/): batches gathered from the one prepared
// data tensor, their augmentations and their step-seeded draws. Internal to choreo_ml
// (LibTorch); shared by the trainer and evaluation.
//
// Legend: B batch, L window length, D model dims (points*3 or PCA components), P points.
#pragma once

#include <torch/torch.h>

#include <optional>

#include "models/network.h"
#include "models/options.h"
#include "preprocess/axes.h"  // horizontal_axes
#include "preprocess/pca.h"
#include "preprocess/pipeline.h"

namespace choreo {

struct LossSetup {
  ModelOptions options;
  PipelineState pipeline;
  int dims = 0;            // points * 3
  int64_t model_dims = 0;  // D of the data tensor
  long long total_steps = 0;  // of the whole run: the VAE's KL warm-up is a fraction of it
  // Left-right mirroring (common.mirror), set by enable_mirror: the mirrored window's dimension
  // d is window[mirror_index[d]] * mirror_sign[d] + mirror_offset[d]. Undefined: off.
  torch::Tensor mirror_index, mirror_sign, mirror_offset;
};

// Turns on mirroring for data of `partners.size()` points in s.pipeline's canonical space
// (partners from mirror_partners; static points stay where they are).
void enable_mirror(LossSetup& s, const std::vector<int>& partners);
// x (..., D) with every frame reflected left for right (enable_mirror must have run).
torch::Tensor mirror_windows(const torch::Tensor& x, const LossSetup& s);

// (B, W, D) windows -> (B, L, D): item b replayed from its first frame at speed[b] (B) frames
// per frame, linearly interpolated; needs (L - 1) * max(speed) + 1 <= W.
torch::Tensor replay_at_speed(const torch::Tensor& windows, int64_t L, const torch::Tensor& speed);

// (B, L, D) phrases with a random `fraction` of them reversed in time; a pure function of
// (seed, step).
torch::Tensor played_backwards(const torch::Tensor& x, double fraction, uint64_t seed, long long step);

// x + Gaussian noise of standard deviation sd (x's units) on every element; a pure function of
// (seed, step).
torch::Tensor with_noise(const torch::Tensor& x, double sd, uint64_t seed, long long step);

// The generator of one step's draws: a pure function of (seed, step), so that a resumed run
// draws what the uninterrupted one would. XOR the seed with a constant for a draw of its own.
torch::Generator step_generator(uint64_t seed, long long step);
// x (B, ..., D) with a random half of its B items mirrored (enable_mirror); x as it is when
// mirroring is off. Its own generator, so that turning it on leaves the other draws alone.
torch::Tensor mirrored_half(const torch::Tensor& x, const LossSetup& s, uint64_t seed, long long step);
// Σ over frames and points of the Euclidean distance between canonical (..., P*3) tensors.
torch::Tensor point_error_sum(const torch::Tensor& a, const torch::Tensor& b);

// Canonical rows (rows, P*3) on the CPU -> the network's rows: PCA codes for a PCA RNN, and a
// travelling RNN's centre steps (rows, 2, canonical) appended times `gain`; the rows themselves
// otherwise. What training and evaluation both feed the network.
torch::Tensor model_space_rows(const torch::Tensor& canonical, const std::optional<Pca>& pca,
                               const float* steps, float gain);

// data (rows, D), starts (B) -> (B, L, D): one index_select, no per-window copies.
torch::Tensor gather_windows(const torch::Tensor& data, const torch::Tensor& starts, int64_t length);

// Frames a VAE training window reads: seq_len, or more when phrases are replayed faster.
int time_warped_window(const SeqVaeOptions& o);

// The VAE's divisor of the MSE: the capture resolution in canonical units, squared.
double vae_resolution_canonical(const SeqVaeOptions& o, const PipelineState& p);
// β at `step` of the ELBO: ramps linearly from 0 to beta over the first kl_warmup of the run.
double vae_beta_at(const SeqVaeOptions& o, long long step, long long total_steps);

}  // namespace choreo

// Sequence VAE: a phrase of l frames -> one latent point -> a phrase. Encoder: LSTM stack over
// the phrase, its last hidden state -> dense (ReLU) -> mu, log σ². Decoder mirrors it: dense
// (ReLU) from z, repeated over l timesteps (with time_input: beside 3 channels saying where in
// the phrase each step is) -> LSTM stack -> linear to D.
//
// arch "conv" (the quick preset) replaces both LSTM stacks by 1-D convolutions over time: the
// encoder halves the phrase three times (L -> L/8, H channels) and reads all of it, not only a
// last hidden state that has forgotten how the phrase began; the decoder grows an (H, L/8)
// grid from z back to L frames (linear upsampling, then a width-5 convolution, so no
// checkerboard jitter). At the quick sizes it has about 0.6x the LSTM's multiply-adds per phrase
// (~10 M vs ~16 M, counted by hand), but each layer is one GEMM over the whole phrase instead of
// l small sequential steps, so it trains several times faster.
//
// arch "conv-grid" (the quick preset since 2026-12-17) keeps those convolutions but drops the
// dense layers around z: μ and log σ² are Z / (L/8) channels at each of the L/8 times of the
// encoder's grid, and the decoder starts from that grid. Each eighth of the phrase is described
// where it happens, not by one vector that has to place every movement in time, and on
// held-out takes it reconstructs far better (docs/benchmarks.md, "A latent per eighth of the
// phrase"). z is still one flat (B, Z) vector, channel by channel, to everything outside.
// (latent_every 4 or 2 puts the grid's times closer: the encoder halves fewer times.)
//
// A phrase read from a take (eval, vary, the studio, live) goes through infer: the encoder's μ
// is its first guess, refine_steps Adam steps on that phrase's ELBO move it to the latent the
// decoder reconstructs the phrase from best (docs/benchmarks.md, "The encoder's first guess,
// refined").
//
// Legend: B batch, L phrase length, D dims, H LSTM width (conv: channels), E dense width,
// Z latent.
#pragma once

#include <torch/torch.h>

#include <utility>

#include "models/options.h"
#include "preprocess/pipeline.h"

namespace choreo {

struct SeqVaeImpl : torch::nn::Module {
  SeqVaeImpl(int64_t dims, const SeqVaeOptions& options);
  // (B, L, D) -> mu (B, Z), logvar (B, Z)
  std::pair<torch::Tensor, torch::Tensor> encode(const torch::Tensor& x);
  // (B, Z) -> (B, L, D)
  torch::Tensor decode(const torch::Tensor& z, int64_t length);
  // What a phrase's latent is (eval, vary, the studio): encode, then options.refine_steps Adam
  // steps on mu alone against each phrase's ELBO. recon_sigma: the decoder's standard
  // deviation in the data's units (vae_recon_sigma_canonical). (B, L, D) -> mu, logvar (B, Z).
  std::pair<torch::Tensor, torch::Tensor> infer(const torch::Tensor& x, double recon_sigma);
  // infer's second half: the encoder's (mu, logvar) of x -> mu after options.refine_steps steps
  // (mu itself at 0).
  torch::Tensor refine(const torch::Tensor& x, const torch::Tensor& mu, const torch::Tensor& logvar,
                       double recon_sigma);
  // `steps` Adam steps on z from z0 against the ELBO of x where `mask` is 1 (undefined: all of
  // it): what refine does, and what directed generation does with only some frames and joints
  // known. (B, L, D) x and mask, (B, Z) z0 and logvar -> z (B, Z).
  torch::Tensor descend(const torch::Tensor& x, const torch::Tensor& mask, const torch::Tensor& z0,
                        const torch::Tensor& logvar, double recon_sigma, int steps);
  // The shortest phrase length >= frames that encode and decode take: seq_len, or for conv-grid
  // (convolutional in time) a multiple of latent_every of at least seq_len.
  int64_t decodable_length(int64_t frames) const;

  int64_t dims;
  SeqVaeOptions options;
  torch::nn::LSTM enc_lstm{nullptr}, dec_lstm{nullptr};
  torch::nn::Linear enc_dense{nullptr}, mu{nullptr}, logvar{nullptr}, dec_dense{nullptr},
      out{nullptr};
  // arch "conv": enc_conv[0] reads D channels, enc_conv[1..3] halve the length; dec_grid maps
  // dense(z) to the (H, L/8) grid, dec_conv[0..2] follow each doubling, dec_out writes D.
  torch::nn::ModuleList enc_conv{nullptr}, dec_conv{nullptr};
  torch::nn::Linear dec_grid{nullptr};
  torch::nn::Conv1d dec_out{nullptr};
  // arch "conv-grid": the latent is a grid of Z / T channels at each of the T = L / latent_every
  // times; mu_grid and logvar_grid read it off the encoder's last grid, dec_in starts the
  // decoder's.
  // They replace enc_dense, mu, logvar, dec_dense and dec_grid.
  torch::nn::Conv1d mu_grid{nullptr}, logvar_grid{nullptr}, dec_in{nullptr};

 private:
  bool conv() const { return options.arch == "conv" || grid(); }
  bool grid() const { return options.arch == "conv-grid"; }
  // conv arches: how many times the encoder halves the phrase (L -> L/8 for conv; conv-grid
  // down to its grid's length, L / latent_every).
  int halvings() const {
    return !grid() ? 3 : options.latent_every == 2 ? 1 : options.latent_every == 4 ? 2 : 3;
  }
  // conv arches: h with options.dropout of it zeroed while training; h itself otherwise.
  torch::Tensor dropped(const torch::Tensor& h) const;
  // options.bf16 on a CPU that multiplies bfloat16 in hardware: the LSTMs run through
  // models/lstm_bptt.h on CPU tensors (CUDA keeps LibTorch's, i.e. cuDNN's, LSTM).
  bool bf16_lstm = false;
};
TORCH_MODULE(SeqVae);

// The ELBO's reconstruction term per phrase in nats (o.recon: gaussian or distance), the
// decoder's standard deviation recon_sigma in the data's units: (B, L, D) twice -> (B).
torch::Tensor vae_reconstruction_nll(const SeqVaeOptions& o, const torch::Tensor& recon,
                                     const torch::Tensor& x, double recon_sigma);
// KL(N(mu, exp(logvar)) || N(0, 1)) per phrase and unit: (B, Z) twice -> (B, Z).
torch::Tensor vae_kl(const torch::Tensor& mu, const torch::Tensor& logvar);
// A length in mm in canonical units (an unknown unit: mm read as 1/1000 of the cube).
double vae_mm_canonical(double length_mm, const PipelineState& p);
// The ELBO decoder's standard deviation (recon_mm) in canonical units.
double vae_recon_sigma_canonical(const SeqVaeOptions& o, const PipelineState& p);

}  // namespace choreo

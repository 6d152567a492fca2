// Sequence VAE: a phrase of l frames -> one latent point -> a phrase. Encoder: LSTM stack over
// the phrase, its last hidden state -> dense (ReLU) -> mu, log σ². Decoder mirrors it: dense
// (ReLU) from z, repeated over l timesteps (with time_input: beside 3 channels saying where in
// the phrase each step is) -> LSTM stack -> linear to D.
//
// Legend: B batch, L phrase length, D dims, H LSTM width, E dense width, Z latent.
#pragma once

#include <torch/torch.h>

#include <utility>

#include "models/options.h"

namespace choreo {

struct SeqVaeImpl : torch::nn::Module {
  SeqVaeImpl(int64_t dims, const SeqVaeOptions& options);
  // (B, L, D) -> mu (B, Z), logvar (B, Z)
  std::pair<torch::Tensor, torch::Tensor> encode(const torch::Tensor& x);
  // (B, Z) -> (B, L, D)
  torch::Tensor decode(const torch::Tensor& z, int64_t length);

  int64_t dims;
  SeqVaeOptions options;
  torch::nn::LSTM enc_lstm{nullptr}, dec_lstm{nullptr};
  torch::nn::Linear enc_dense{nullptr}, mu{nullptr}, logvar{nullptr}, dec_dense{nullptr},
      out{nullptr};
};
TORCH_MODULE(SeqVae);

}  // namespace choreo

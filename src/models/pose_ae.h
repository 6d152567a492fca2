// Pose autoencoder: one frame (D = points*3) -> latent -> one frame, LeakyReLU(0.2) between
// dense layers (the paper: D -> 64 -> 64 -> 32 -> 64 -> 64 -> D).
//
// Legend: N frames, D dims, Z latent.
#pragma once

#include <torch/torch.h>

#include "models/options.h"

namespace choreo {

struct PoseAeImpl : torch::nn::Module {
  PoseAeImpl(int64_t dims, const PoseAeOptions& options);
  torch::Tensor encode(const torch::Tensor& x);  // (N, D) -> (N, Z)
  torch::Tensor decode(const torch::Tensor& z);  // (N, Z) -> (N, D)
  torch::Tensor forward(const torch::Tensor& x) { return decode(encode(x)); }

  int64_t dims;
  PoseAeOptions options;
  torch::nn::Sequential encoder{nullptr}, decoder{nullptr};
};
TORCH_MODULE(PoseAe);

}  // namespace choreo

// Mixture Density Network head and its negative log-likelihood (the paper's appendix A):
//   p(t|x) = Σ_i α_i(x) φ_i(t|x),  φ_i = N(t; μ_i, σ_i² I) over c = n*D dimensions.
// The NLL is computed as -logsumexp_i(log α_i + log φ_i), never as the log of a sum of
// densities: in 159 dimensions each density underflows float32 long before training converges.
//
// Legend: B batch, T timesteps, K mixtures, O = n*D outputs per step.
#pragma once

#include <torch/torch.h>

namespace choreo {

struct MdnParams {
  torch::Tensor logits;     // (..., K)     softmax gives the mixture weights α
  torch::Tensor means;      // (..., K, O)
  torch::Tensor log_sigma;  // (..., K) isotropic, or (..., K, O) per dimension
};

// Minimum and maximum log σ: keeps the NLL finite when a component collapses on a point.
constexpr double kMinLogSigma = -9.0;
constexpr double kMaxLogSigma = 9.0;

struct MdnHeadImpl : torch::nn::Module {
  MdnHeadImpl(int64_t in_features, int64_t outputs, int64_t mixtures, bool per_dim_sigma);
  MdnParams forward(const torch::Tensor& h);  // (..., H) -> params over (...)

  int64_t outputs, mixtures;
  bool per_dim_sigma;
  torch::nn::Linear proj{nullptr};
};
TORCH_MODULE(MdnHead);

// (..., O) the mean of each position's most likely component: the network's point prediction.
torch::Tensor mdn_likely_mean(const MdnParams& p);

// (...,) negative log-likelihood of `target` (..., O) under the mixture; natural log.
torch::Tensor mdn_nll(const MdnParams& p, const torch::Tensor& target);

}  // namespace choreo

#include "models/mdn.h"

#include <cmath>

namespace choreo {

MdnHeadImpl::MdnHeadImpl(int64_t in_features, int64_t outputs_, int64_t mixtures_,
                         bool per_dim_sigma_)
    : outputs(outputs_), mixtures(mixtures_), per_dim_sigma(per_dim_sigma_) {
  int64_t sigma_count = per_dim_sigma ? mixtures * outputs : mixtures;
  proj = register_module(
      "proj", torch::nn::Linear(torch::nn::LinearOptions(in_features,
                                                         mixtures + mixtures * outputs + sigma_count)));
}

MdnParams MdnHeadImpl::forward(const torch::Tensor& h) {
  torch::Tensor y = proj->forward(h);  // (..., K + K*O + S)
  auto lead = h.sizes().vec();
  lead.pop_back();
  MdnParams p;
  p.logits = y.narrow(-1, 0, mixtures);  // (..., K)
  auto mean_shape = lead;
  mean_shape.push_back(mixtures);
  mean_shape.push_back(outputs);
  p.means = y.narrow(-1, mixtures, mixtures * outputs).reshape(mean_shape);  // (..., K, O)
  torch::Tensor s = y.narrow(-1, mixtures + mixtures * outputs,
                             per_dim_sigma ? mixtures * outputs : mixtures);
  if (per_dim_sigma) s = s.reshape(mean_shape);  // (..., K, O)
  p.log_sigma = s.clamp(kMinLogSigma, kMaxLogSigma);
  return p;
}

torch::Tensor mdn_likely_mean(const MdnParams& p) {
  torch::Tensor k = p.logits.argmax(-1, /*keepdim=*/true);          // (..., 1)
  auto shape = p.means.sizes().vec();
  shape[shape.size() - 2] = 1;
  torch::Tensor idx = k.unsqueeze(-1).expand(shape);                // (..., 1, O)
  return p.means.gather(-2, idx).squeeze(-2);                       // (..., O)
}

torch::Tensor mdn_nll(const MdnParams& p, const torch::Tensor& target) {
  const int64_t outputs = p.means.size(-1);
  torch::Tensor diff = target.unsqueeze(-2) - p.means;  // (..., K, O)
  torch::Tensor log_phi;                                // (..., K)
  const double half_log_2pi = 0.5 * std::log(2.0 * M_PI);
  if (p.log_sigma.dim() == p.means.dim()) {
    torch::Tensor inv_var = torch::exp(-2.0 * p.log_sigma);  // (..., K, O)
    log_phi = -(0.5 * diff.square() * inv_var + p.log_sigma).sum(-1) - outputs * half_log_2pi;
  } else {
    torch::Tensor sq = diff.square().sum(-1);  // (..., K)
    log_phi = -0.5 * sq * torch::exp(-2.0 * p.log_sigma) - double(outputs) * p.log_sigma -
              outputs * half_log_2pi;
  }
  torch::Tensor log_alpha = torch::log_softmax(p.logits, -1);  // (..., K)
  return -torch::logsumexp(log_alpha + log_phi, -1);
}

}  // namespace choreo

// The duet partner network: the given dancer's features (duet/partner_features.h) in, through a
// dense layer and a causal LSTM, the partner's features out, frame by frame. Causal by
// construction, so the same weights answer a whole take at once and a live stream one frame at a
// time. Internal to choreo_ml (LibTorch); models/partner_model.h is the facade.
#pragma once

#include <torch/torch.h>

#include <tuple>

namespace choreo {

struct PartnerNetImpl : torch::nn::Module {
  PartnerNetImpl(int64_t inputs, int64_t outputs, int64_t hidden, int64_t layers);
  using State = std::tuple<torch::Tensor, torch::Tensor>;
  // x (B, T, inputs) normalised -> (B, T, outputs) normalised; `state` carried when given.
  torch::Tensor forward(const torch::Tensor& x, State* state = nullptr);

  torch::nn::Linear in{nullptr};   // "embed" in the archive: TorchScript reads "in" as a keyword
  torch::nn::LSTM lstm{nullptr};
  torch::nn::Linear out{nullptr};  // "head"
};
TORCH_MODULE(PartnerNet);

}  // namespace choreo

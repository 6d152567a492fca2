// Copies a LibTorch LSTM's weights into the plain LstmWeights that FastLstm packs. Internal to
// choreo_ml (LibTorch).
#pragma once

#include <torch/torch.h>

#include <vector>

#include "models/fast_lstm.h"

namespace choreo {

inline std::vector<float> tensor_floats(const torch::Tensor& t) {
  torch::Tensor c = t.detach().to(torch::kCPU, torch::kFloat32).contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

// Every layer of a unidirectional LSTM (weight_ih_l{k}, weight_hh_l{k}, bias_ih_l{k},
// bias_hh_l{k}); throws choreo::Error (Unsupported) for bidirectional or projected LSTMs.
std::vector<LstmWeights> pack_lstm(const torch::nn::LSTM& lstm);

}  // namespace choreo

#include "models/partner_net.h"

namespace choreo {

PartnerNetImpl::PartnerNetImpl(int64_t inputs, int64_t outputs, int64_t hidden, int64_t layers) {
  in = register_module("embed", torch::nn::Linear(inputs, hidden));
  lstm = register_module(
      "lstm", torch::nn::LSTM(torch::nn::LSTMOptions(hidden, hidden).num_layers(layers).batch_first(true)));
  out = register_module("head", torch::nn::Linear(hidden, outputs));
}

torch::Tensor PartnerNetImpl::forward(const torch::Tensor& x, State* state) {
  torch::Tensor h = torch::tanh(in->forward(x));
  std::tuple<torch::Tensor, std::tuple<torch::Tensor, torch::Tensor>> r =
      state && std::get<0>(*state).defined() ? lstm->forward(h, *state) : lstm->forward(h);
  if (state) *state = std::get<1>(r);
  return out->forward(std::get<0>(r));
}

}  // namespace choreo

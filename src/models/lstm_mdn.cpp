#include "models/lstm_mdn.h"

namespace choreo {

LstmMdnImpl::LstmMdnImpl(int64_t dims_, const LstmMdnOptions& options_)
    : dims(dims_), options(options_) {
  lstm = register_module(
      "lstm", torch::nn::LSTM(torch::nn::LSTMOptions(dims, options.hidden)
                                  .num_layers(options.layers)
                                  .batch_first(true)));
  head = register_module("head", MdnHead(options.hidden, dims * options.predict,
                                         options.mixtures, options.per_dim_sigma));
}

MdnParams LstmMdnImpl::forward(const torch::Tensor& x, std::optional<LstmState>* state) {
  std::tuple<torch::Tensor, std::tuple<torch::Tensor, torch::Tensor>> out;
  if (state && state->has_value())
    out = lstm->forward(x, **state);
  else
    out = lstm->forward(x);
  if (state) *state = std::get<1>(out);
  MdnParams p = head->forward(std::get<0>(out));  // (B, T, H) -> (B, T, ...)
  if (options.residual)  // each of the n proposed frames is an offset from x_t: (B, T, 1, n*D)
    p.means = p.means + x.repeat({1, 1, options.predict}).unsqueeze(-2);
  return p;
}

}  // namespace choreo

#include "models/lstm_pack.h"

#include "motion/error.h"

namespace choreo {

std::vector<LstmWeights> pack_lstm(const torch::nn::LSTM& lstm) {
  const auto& o = lstm->options;
  if (o.bidirectional() || o.proj_size() > 0)
    throw Error(ErrorKind::Unsupported, "fast LSTM: bidirectional or projected LSTMs are not supported");
  if (!o.bias())
    throw Error(ErrorKind::Unsupported, "fast LSTM: LSTMs without biases are not supported");
  auto params = lstm->named_parameters();
  std::vector<LstmWeights> out;
  for (int64_t k = 0; k < o.num_layers(); ++k) {
    const std::string s = std::to_string(k);
    LstmWeights w;
    w.hidden = int(o.hidden_size());
    w.input = int(k == 0 ? o.input_size() : o.hidden_size());
    w.w_ih = tensor_floats(params["weight_ih_l" + s]);
    w.w_hh = tensor_floats(params["weight_hh_l" + s]);
    w.b_ih = tensor_floats(params["bias_ih_l" + s]);
    w.b_hh = tensor_floats(params["bias_hh_l" + s]);
    out.push_back(std::move(w));
  }
  return out;
}

}  // namespace choreo

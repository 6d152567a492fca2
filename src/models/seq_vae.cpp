#include "models/seq_vae.h"

namespace choreo {

namespace {
constexpr int64_t kTimeChannels = 3;
}  // namespace

SeqVaeImpl::SeqVaeImpl(int64_t dims_, const SeqVaeOptions& o) : dims(dims_), options(o) {
  auto lstm = [&](int64_t in) {
    return torch::nn::LSTM(torch::nn::LSTMOptions(in, o.hidden).num_layers(o.layers).batch_first(true));
  };
  enc_lstm = register_module("enc_lstm", lstm(dims));
  enc_dense = register_module("enc_dense", torch::nn::Linear(o.hidden, o.dense));
  mu = register_module("mu", torch::nn::Linear(o.dense, o.latent));
  logvar = register_module("logvar", torch::nn::Linear(o.dense, o.latent));
  dec_dense = register_module("dec_dense", torch::nn::Linear(o.latent, o.dense));
  dec_lstm = register_module("dec_lstm", lstm(o.dense + (o.time_input ? kTimeChannels : 0)));
  out = register_module("out", torch::nn::Linear(o.hidden, dims));
}

std::pair<torch::Tensor, torch::Tensor> SeqVaeImpl::encode(const torch::Tensor& x) {
  torch::Tensor h = std::get<0>(enc_lstm->forward(x));       // (B, L, H)
  h = h.select(1, h.size(1) - 1);                             // (B, H)
  torch::Tensor e = torch::relu(enc_dense->forward(h));       // (B, E)
  return {mu->forward(e), logvar->forward(e)};                // (B, Z) each
}

torch::Tensor SeqVaeImpl::decode(const torch::Tensor& z, int64_t length) {
  torch::Tensor e = torch::relu(dec_dense->forward(z));              // (B, E)
  torch::Tensor seq = e.unsqueeze(1).expand({e.size(0), length, e.size(1)});  // (B, L, E)
  if (options.time_input) {
    // (L, 3): t/l, sin 2πt/l, cos 2πt/l, the same for every phrase of the batch.
    torch::Tensor t = torch::arange(length, e.options()) / double(length);
    torch::Tensor clock = torch::stack({t, torch::sin(2 * M_PI * t), torch::cos(2 * M_PI * t)}, 1);
    seq = torch::cat({seq, clock.unsqueeze(0).expand({e.size(0), length, kTimeChannels})}, 2);  // (B, L, E+3)
  }
  torch::Tensor h = std::get<0>(dec_lstm->forward(seq.contiguous()));         // (B, L, H)
  return out->forward(h);                                            // (B, L, D)
}

}  // namespace choreo

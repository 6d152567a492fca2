#include "models/seq_vae.h"

#include "models/lstm_bptt.h"

namespace choreo {

namespace {
constexpr int64_t kTimeChannels = 3;
constexpr int64_t kConvShrink = 8;  // three halvings
}  // namespace

namespace F = torch::nn::functional;

SeqVaeImpl::SeqVaeImpl(int64_t dims_, const SeqVaeOptions& o) : dims(dims_), options(o) {
  if (conv()) {
    using torch::nn::Conv1dOptions;
    const int64_t H = o.hidden, cells = H * (o.seq_len / kConvShrink);
    enc_conv = register_module("enc_conv", torch::nn::ModuleList());
    enc_conv->push_back(torch::nn::Conv1d(Conv1dOptions(dims, H, 5).padding(2)));
    for (int i = 0; i < 3; ++i)
      enc_conv->push_back(torch::nn::Conv1d(Conv1dOptions(H, H, 4).stride(2).padding(1)));
    if (grid()) {
      // Each of the L/8 times keeps its own latent channels: a width-3 convolution reads them
      // off the encoder's grid and back into the decoder's, so no layer sees the whole phrase.
      const int64_t C = o.latent / (o.seq_len / kConvShrink);
      mu_grid = register_module("mu_grid", torch::nn::Conv1d(Conv1dOptions(H, C, 3).padding(1)));
      logvar_grid =
          register_module("logvar_grid", torch::nn::Conv1d(Conv1dOptions(H, C, 3).padding(1)));
      dec_in = register_module("dec_in", torch::nn::Conv1d(Conv1dOptions(C, H, 3).padding(1)));
    } else {
      enc_dense = register_module("enc_dense", torch::nn::Linear(cells, o.dense));
      mu = register_module("mu", torch::nn::Linear(o.dense, o.latent));
      logvar = register_module("logvar", torch::nn::Linear(o.dense, o.latent));
      dec_dense = register_module("dec_dense", torch::nn::Linear(o.latent, o.dense));
      dec_grid = register_module("dec_grid", torch::nn::Linear(o.dense, cells));
    }
    dec_conv = register_module("dec_conv", torch::nn::ModuleList());
    for (int i = 0; i < 3; ++i) dec_conv->push_back(torch::nn::Conv1d(Conv1dOptions(H, H, 5).padding(2)));
    dec_out = register_module("dec_out", torch::nn::Conv1d(Conv1dOptions(H, dims, 5).padding(2)));
    return;
  }
  bf16_lstm = o.bf16 && cpu_has_bf16_matmul();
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

torch::Tensor SeqVaeImpl::dropped(const torch::Tensor& h) const {
  if (options.dropout <= 0 || !is_training()) return h;
  return F::dropout(h, F::DropoutFuncOptions().p(options.dropout).training(true));
}

std::pair<torch::Tensor, torch::Tensor> SeqVaeImpl::encode(const torch::Tensor& x) {
  if (conv()) {
    torch::Tensor h = x.transpose(1, 2);  // (B, D, L)
    for (const auto& layer : *enc_conv)
      h = dropped(torch::leaky_relu(layer->as<torch::nn::Conv1d>()->forward(h), 0.2));
    if (grid())  // (B, H, L/8) -> (B, C, L/8) each, flattened channel by channel to (B, Z)
      return {mu_grid->forward(h).flatten(1), logvar_grid->forward(h).flatten(1)};
    torch::Tensor e = torch::relu(enc_dense->forward(h.flatten(1)));  // (B, H*L/8) -> (B, E)
    return {mu->forward(e), logvar->forward(e)};
  }
  torch::Tensor h = bf16_lstm && x.is_cpu() ? lstm_bptt(enc_lstm, x, LstmMath::Bf16)
                                            : std::get<0>(enc_lstm->forward(x));  // (B, L, H)
  h = h.select(1, h.size(1) - 1);                             // (B, H)
  torch::Tensor e = torch::relu(enc_dense->forward(h));       // (B, E)
  return {mu->forward(e), logvar->forward(e)};                // (B, Z) each
}

torch::Tensor SeqVaeImpl::decode(const torch::Tensor& z, int64_t length) {
  if (conv()) {
    TORCH_CHECK(length == options.seq_len, "the conv VAE decodes phrases of ", options.seq_len,
                " frames, not ", length);
    torch::Tensor h;
    if (grid()) {
      const int64_t T = options.seq_len / kConvShrink;
      h = torch::leaky_relu(dec_in->forward(z.view({z.size(0), -1, T})), 0.2);  // (B, H, L/8)
    } else {
      torch::Tensor e = torch::relu(dec_dense->forward(z));           // (B, E)
      h = dec_grid->forward(e).view({z.size(0), options.hidden, -1});  // (B, H, L/8)
    }
    for (const auto& layer : *dec_conv) {
      h = F::interpolate(h, F::InterpolateFuncOptions()
                                .scale_factor(std::vector<double>{2.0})
                                .mode(torch::kLinear)
                                .align_corners(false));                           // (B, H, 2x)
      h = dropped(torch::leaky_relu(layer->as<torch::nn::Conv1d>()->forward(h), 0.2));
    }
    return dec_out->forward(h).transpose(1, 2);  // (B, D, L) -> (B, L, D)
  }
  torch::Tensor e = torch::relu(dec_dense->forward(z));              // (B, E)
  // The paper's decoder reads the same dense(z) at every step.
  if (bf16_lstm && z.is_cpu() && !options.time_input)
    return out->forward(lstm_bptt_repeated(dec_lstm, e, length, LstmMath::Bf16));
  torch::Tensor seq = e.unsqueeze(1).expand({e.size(0), length, e.size(1)});  // (B, L, E)
  if (options.time_input) {
    // (L, 3): t/l, sin 2πt/l, cos 2πt/l, the same for every phrase of the batch.
    torch::Tensor t = torch::arange(length, e.options()) / double(length);
    torch::Tensor clock = torch::stack({t, torch::sin(2 * M_PI * t), torch::cos(2 * M_PI * t)}, 1);
    seq = torch::cat({seq, clock.unsqueeze(0).expand({e.size(0), length, kTimeChannels})}, 2);  // (B, L, E+3)
  }
  seq = seq.contiguous();
  torch::Tensor h = bf16_lstm && z.is_cpu() ? lstm_bptt(dec_lstm, seq, LstmMath::Bf16)
                                            : std::get<0>(dec_lstm->forward(seq));  // (B, L, H)
  return out->forward(h);                                            // (B, L, D)
}

}  // namespace choreo

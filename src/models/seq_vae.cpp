#include "models/seq_vae.h"

#include "models/lstm_bptt.h"
#include "motion/motion.h"  // millimetres_per_unit

namespace choreo {

namespace {
constexpr int64_t kTimeChannels = 3;
constexpr int64_t kConvShrink = 8;  // arch conv: three halvings
constexpr int kConvLayers = 3;      // encoder layers after the first, decoder layers before the last
// Adam's step for the latent refinement (infer): on held-out salsa and Bandai-Namco phrases 0.02
// and 0.1 reach the same error, 0.05 in ~40 steps.
constexpr double kRefineLr = 0.05;
}  // namespace

namespace F = torch::nn::functional;

SeqVaeImpl::SeqVaeImpl(int64_t dims_, const SeqVaeOptions& o) : dims(dims_), options(o) {
  if (conv()) {
    using torch::nn::Conv1dOptions;
    const int64_t H = o.hidden, cells = H * (o.seq_len / kConvShrink);
    enc_conv = register_module("enc_conv", torch::nn::ModuleList());
    enc_conv->push_back(torch::nn::Conv1d(Conv1dOptions(dims, H, 5).padding(2)));
    // A finer latent grid halves fewer times; the unstrided layers keep the encoder as deep.
    for (int i = 0; i < kConvLayers; ++i)
      enc_conv->push_back(i < halvings()
                              ? torch::nn::Conv1d(Conv1dOptions(H, H, 4).stride(2).padding(1))
                              : torch::nn::Conv1d(Conv1dOptions(H, H, 5).padding(2)));
    if (grid()) {
      // Each of the grid's times keeps its own latent channels: a width-3 convolution reads them
      // off the encoder's grid and back into the decoder's, so no layer sees the whole phrase.
      const int64_t C = o.latent / (o.seq_len / o.latent_every);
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
    for (int i = 0; i < kConvLayers; ++i)
      dec_conv->push_back(torch::nn::Conv1d(Conv1dOptions(H, H, 5).padding(2)));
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
    // conv-grid is convolutional in time all through: a grid of any length decodes to
    // latent_every frames a cell (directed generation decodes whole stretches of a take).
    TORCH_CHECK(length == options.seq_len || (grid() && length % options.latent_every == 0),
                "the conv VAE decodes phrases of ", options.seq_len, " frames, not ", length);
    torch::Tensor h;
    if (grid()) {
      const int64_t T = length / options.latent_every;
      h = torch::leaky_relu(dec_in->forward(z.view({z.size(0), -1, T})), 0.2);  // (B, H, T)
    } else {
      torch::Tensor e = torch::relu(dec_dense->forward(z));           // (B, E)
      h = dec_grid->forward(e).view({z.size(0), options.hidden, -1});  // (B, H, L/8)
    }
    // The last halvings() layers each double the length first (all three for an L/8 grid).
    for (int i = 0; i < kConvLayers; ++i) {
      const auto& layer = (*dec_conv)[size_t(i)];
      if (i >= kConvLayers - halvings())
        h = F::interpolate(h, F::InterpolateFuncOptions()
                                  .scale_factor(std::vector<double>{2.0})
                                  .mode(torch::kLinear)
                                  .align_corners(false));  // (B, H, 2x)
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

std::pair<torch::Tensor, torch::Tensor> SeqVaeImpl::infer(const torch::Tensor& x, double recon_sigma) {
  auto [mu, logvar] = encode(x);
  return {refine(x, mu, logvar, recon_sigma), logvar};
}

torch::Tensor SeqVaeImpl::refine(const torch::Tensor& x, const torch::Tensor& mu,
                                 const torch::Tensor& logvar, double recon_sigma) {
  return descend(x, torch::Tensor(), mu, logvar, recon_sigma, options.refine_steps);
}

torch::Tensor SeqVaeImpl::descend(const torch::Tensor& x, const torch::Tensor& mask,
                                  const torch::Tensor& z0, const torch::Tensor& logvar,
                                  double recon_sigma, int steps) {
  if (steps <= 0) return z0;
  // Gradients for z alone (autograd::grad, so no weight gathers any), also under a caller's
  // NoGradGuard; Adam by hand, per element, so the phrases of a batch stay independent.
  torch::AutoGradMode enable(true);
  const int64_t L = x.size(1);
  const torch::Tensor lv = logvar.detach();
  // Masked: unknown samples count for nothing (0 in the mask on both sides of the difference).
  const torch::Tensor target = mask.defined() ? (x * mask).detach() : x.detach();
  torch::Tensor z = z0.detach().clone(), m1 = torch::zeros_like(z), m2 = torch::zeros_like(z);
  const double b1 = 0.9, b2 = 0.999;
  for (int t = 1; t <= steps; ++t) {
    z.requires_grad_(true);
    torch::Tensor recon = decode(z, L);
    if (mask.defined()) recon = recon * mask;
    torch::Tensor loss = (vae_reconstruction_nll(options, recon, target, recon_sigma) +
                          options.beta * vae_kl(z, lv).sum(1))
                             .sum();
    torch::Tensor g = torch::autograd::grad({loss}, {z})[0];
    m1 = b1 * m1 + (1 - b1) * g;
    m2 = b2 * m2 + (1 - b2) * g.square();
    const torch::Tensor step = (m1 / (1 - std::pow(b1, t))) / ((m2 / (1 - std::pow(b2, t))).sqrt() + 1e-8);
    z = (z.detach() - kRefineLr * step).detach();
  }
  return z;
}

int64_t SeqVaeImpl::decodable_length(int64_t frames) const {
  if (!grid()) return options.seq_len;
  const int64_t every = options.latent_every;
  return std::max<int64_t>(options.seq_len, (frames + every - 1) / every * every);
}

torch::Tensor vae_kl(const torch::Tensor& mu, const torch::Tensor& logvar) {
  return -0.5 * (1 + logvar - mu.square() - logvar.exp());
}

torch::Tensor vae_reconstruction_nll(const SeqVaeOptions& o, const torch::Tensor& recon,
                                     const torch::Tensor& x, double sx) {
  if (o.recon == "distance") {
    // sqrt(d² + ε²): the distance's gradient stays finite where a point is exact (static ones).
    const double eps = 1e-3 * sx;
    torch::Tensor d2 = (recon - x).view({x.size(0), x.size(1), -1, 3}).square().sum(3);  // (B, L, P)
    return (d2 + eps * eps).sqrt().sum({1, 2}) / sx;
  }
  return (recon - x).square().sum({1, 2}) / (2.0 * sx * sx);
}

double vae_mm_canonical(double length_mm, const PipelineState& p) {
  double mm = millimetres_per_unit(p.unit);
  if (mm <= 0) return length_mm * 1e-3;  // unknown unit: as for the resolution
  return length_mm / mm * p.scale;
}

double vae_recon_sigma_canonical(const SeqVaeOptions& o, const PipelineState& p) {
  return vae_mm_canonical(o.recon_mm, p);
}

}  // namespace choreo

#include "train/losses.h"

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>

#include "models/mdn.h"

namespace choreo {

torch::Tensor gather_windows(const torch::Tensor& data, const torch::Tensor& starts,
                             int64_t length) {
  torch::Tensor offsets = torch::arange(length, starts.options());             // (L)
  torch::Tensor idx = (starts.unsqueeze(1) + offsets.unsqueeze(0)).reshape(-1);  // (B*L)
  return data.index_select(0, idx).view({starts.size(0), length, data.size(1)});  // (B, L, D)
}

double vae_resolution_canonical(const SeqVaeOptions& o, const PipelineState& p) {
  double mm = millimetres_per_unit(p.unit);
  if (mm <= 0) return o.resolution_mm * 1e-3;  // unknown unit: 1/1000 of the canonical cube
  return o.resolution_mm / mm * p.scale;
}

long long frames_per_step_window(const LossSetup& s, int window_length) {
  switch (s.options.family) {
    case Family::Rnn:
      return s.options.rnn.mode == RnnMode::Windows ? s.options.rnn.lookback : s.options.rnn.chunk;
    case Family::PoseAe: return 1;
    case Family::SeqVae: return window_length;
  }
  return 1;
}

namespace {

torch::Generator step_generator(uint64_t seed, long long step) {
  return at::make_generator<at::CPUGeneratorImpl>(seed * 6364136223846793005ull +
                                                   uint64_t(step) * 1442695040888963407ull + 1);
}

// The two horizontal coordinate indices (x, z for Y-up; x, y for Z-up).
std::pair<int64_t, int64_t> horizontal_axes(UpAxis up) {
  return up == UpAxis::Y ? std::pair<int64_t, int64_t>{0, 2} : std::pair<int64_t, int64_t>{0, 1};
}

// RNN on sliding windows: context (B, m, D), target the next n frames flattened (B, n*D).
torch::Tensor rnn_window_nll(const Network& net, const LossSetup& s, const torch::Tensor& seq) {
  const int64_t m = s.options.rnn.lookback, n = s.options.rnn.predict, B = seq.size(0);
  torch::Tensor x = seq.narrow(1, 0, m);                         // (B, m, D)
  torch::Tensor target = seq.narrow(1, m, n).reshape({B, -1});   // (B, n*D)
  MdnParams p = net.rnn->forward(x);
  MdnParams last{p.logits.select(1, m - 1), p.means.select(1, m - 1), p.log_sigma.select(1, m - 1)};
  return mdn_nll(last, target) / double(n);  // (B) per predicted frame
}

}  // namespace

torch::Tensor training_loss(const Network& net, const LossSetup& s, const torch::Tensor& data,
                            const torch::Tensor& starts, uint64_t seed, long long step) {
  const ModelOptions& o = s.options;
  const int64_t B = starts.size(0);
  switch (o.family) {
    case Family::Rnn: {
      if (o.rnn.mode == RnnMode::Windows)
        return rnn_window_nll(net, s, gather_windows(data, starts, o.rnn.lookback + o.rnn.predict)).mean();
      const int64_t T = o.rnn.chunk, n = o.rnn.predict;
      torch::Tensor seq = gather_windows(data, starts, T + n);  // (B, T+n, D)
      torch::Tensor x = seq.narrow(1, 0, T);                     // (B, T, D)
      // Target at step t: frames t+1 .. t+n, flattened.        (B, T, n*D)
      torch::Tensor target = seq.narrow(1, 1, T + n - 1).unfold(1, n, 1).transpose(2, 3).reshape({B, T, -1});
      return (mdn_nll(net.rnn->forward(x), target) / double(n)).mean();
    }
    case Family::PoseAe: {
      torch::Tensor x = data.index_select(0, starts);  // (B, D)
      if (o.pose_ae.offset_augment > 0) {
        auto gen = step_generator(seed, step);
        torch::Tensor r = torch::rand({B, 2}, gen).to(x.device()) * o.pose_ae.offset_augment;  // (B, 2)
        auto [a, b] = horizontal_axes(s.pipeline.up);
        torch::Tensor off = torch::zeros({B, 3}, x.options());
        off.select(1, a).copy_(r.select(1, 0));
        off.select(1, b).copy_(r.select(1, 1));
        x = (x.view({B, -1, 3}) + off.unsqueeze(1)).view({B, -1});  // (B, P*3)
      }
      return torch::mse_loss(net.pose_ae->forward(x), x);
    }
    case Family::SeqVae: {
      const int64_t L = o.seq_vae.seq_len;
      torch::Tensor x = gather_windows(data, starts, L);  // (B, L, D)
      auto gen = step_generator(seed, step);
      if (o.seq_vae.rotate) {
        double theta = torch::rand({1}, gen).item<double>() * 2.0 * M_PI;
        double c = std::cos(theta), sn = std::sin(theta);
        auto [a, b] = horizontal_axes(s.pipeline.up);
        float r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        r[a * 3 + a] = float(c);
        r[a * 3 + b] = float(-sn);
        r[b * 3 + a] = float(sn);
        r[b * 3 + b] = float(c);
        torch::Tensor rot = torch::from_blob(r, {3, 3}, torch::kFloat32).clone();
        // (B, L, P, 3) x (3, 3)^T: every point rotated about the up axis through the origin.
        x = torch::matmul(x.view({B, L, -1, 3}), rot.to(x.device()).t()).reshape({B, L, -1});
      }
      auto [mu, logvar] = net.seq_vae->encode(x);                           // (B, Z)
      torch::Tensor eps = torch::randn(mu.sizes(), gen).to(mu.device());
      torch::Tensor z = mu + torch::exp(0.5 * logvar) * eps;
      torch::Tensor recon = net.seq_vae->decode(z, L);                      // (B, L, D)
      double res = vae_resolution_canonical(o.seq_vae, s.pipeline);
      torch::Tensor mse = torch::mse_loss(recon, x) / (res * res);
      torch::Tensor kl = (-0.5 * (1 + logvar - mu.square() - logvar.exp()).sum(1)).mean();
      return mse + o.seq_vae.kl_weight * kl;
    }
  }
  return {};
}

torch::Tensor validation_loss(const Network& net, const LossSetup& s, const torch::Tensor& data,
                              const torch::Tensor& starts) {
  const ModelOptions& o = s.options;
  switch (o.family) {
    case Family::Rnn:
      return rnn_window_nll(net, s, gather_windows(data, starts, o.rnn.lookback + o.rnn.predict)).mean();
    case Family::PoseAe: {
      torch::Tensor x = data.index_select(0, starts);
      return torch::mse_loss(net.pose_ae->forward(x), x);
    }
    case Family::SeqVae: {
      const int64_t L = o.seq_vae.seq_len;
      torch::Tensor x = gather_windows(data, starts, L);
      auto [mu, logvar] = net.seq_vae->encode(x);
      double res = vae_resolution_canonical(o.seq_vae, s.pipeline);
      torch::Tensor mse = torch::mse_loss(net.seq_vae->decode(mu, L), x) / (res * res);
      torch::Tensor kl = (-0.5 * (1 + logvar - mu.square() - logvar.exp()).sum(1)).mean();
      return mse + o.seq_vae.kl_weight * kl;
    }
  }
  return {};
}

}  // namespace choreo

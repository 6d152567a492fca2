#include "train/losses.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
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

double vae_beta_at(const SeqVaeOptions& o, long long step, long long total_steps) {
  const double warmup = o.kl_warmup * double(total_steps);
  if (warmup <= 0) return o.beta;
  return o.beta * std::min(1.0, double(step) / warmup);
}

void enable_mirror(LossSetup& s, const std::vector<int>& partners) {
  const int64_t P = int64_t(partners.size()), D = 3 * P;
  std::vector<int64_t> index(D);
  std::vector<float> sign(D, 1.0f), offset(D, 0.0f);
  const auto& still = s.pipeline.static_points;
  auto is_static = [&](int p) { return std::find(still.begin(), still.end(), p) != still.end(); };
  for (int p = 0; p < P; ++p) {
    const int from = is_static(p) || is_static(partners[p]) ? p : partners[p];
    for (int c = 0; c < 3; ++c) index[3 * p + c] = 3 * from + c;
    if (is_static(p)) continue;
    // x is the lateral axis whichever way is up (axes.h: forward is +z or -y). In room units
    // x -> -x; canonical x = (room x - shift) * scale, so canonical x -> -x - 2 * shift * scale.
    sign[3 * p] = -1.0f;
    offset[3 * p] = float(-2.0 * s.pipeline.shift[0] * s.pipeline.scale);
  }
  s.mirror_index = torch::tensor(index, torch::kInt64);
  s.mirror_sign = torch::tensor(sign);
  s.mirror_offset = torch::tensor(offset);
}

torch::Tensor mirror_windows(const torch::Tensor& x, const LossSetup& s) {
  const torch::Device d = x.device();
  return x.index_select(-1, s.mirror_index.to(d)) * s.mirror_sign.to(d) + s.mirror_offset.to(d);
}

torch::Tensor replay_at_speed(const torch::Tensor& windows, int64_t L, const torch::Tensor& speed) {
  const int64_t B = windows.size(0), W = windows.size(1), D = windows.size(2);
  torch::Tensor t = (torch::arange(L, torch::kFloat32).unsqueeze(0) * speed.to(torch::kCPU).view({B, 1}))
                        .clamp_max(double(W - 1));                               // (B, L)
  torch::Tensor lo = t.floor().to(torch::kInt64).clamp_max(W - 2);               // (B, L)
  torch::Tensor frac = (t - lo.to(torch::kFloat32)).unsqueeze(2).to(windows.device());  // (B, L, 1)
  lo = lo.to(windows.device()).unsqueeze(2).expand({B, L, D});
  torch::Tensor a = windows.gather(1, lo), b = windows.gather(1, lo + 1);
  return a + (b - a) * frac;
}

int time_warped_window(const SeqVaeOptions& o) {
  if (o.time_warp <= 1.0) return o.seq_len;
  return int(std::ceil((o.seq_len - 1) * o.time_warp)) + 1;
}

long long frames_per_step_window(const LossSetup& s, int window_length) {
  switch (s.options.family) {
    case Family::Rnn:
      return s.options.rnn.mode == RnnMode::Windows ? s.options.rnn.lookback : s.options.rnn.chunk;
    case Family::PoseAe: return 1;
    case Family::SeqVae: return s.options.seq_vae.seq_len;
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

// (3, 3) rotation by theta about the up axis.
torch::Tensor up_rotation(UpAxis up, double theta) {
  const double c = std::cos(theta), sn = std::sin(theta);
  auto [a, b] = horizontal_axes(up);
  float r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  r[a * 3 + a] = float(c);
  r[a * 3 + b] = float(-sn);
  r[b * 3 + a] = float(sn);
  r[b * 3 + b] = float(c);
  return torch::from_blob(r, {3, 3}, torch::kFloat32).clone();
}

bool travels(const LossSetup& s) {
  return s.options.rnn.travel && s.options.rnn.pca <= 0;
}

// A travelling RNN's windows (B, L, P*3), each shifted by its own random horizontal offset in
// ±0.5 canonical units (the static points stay where they are, at 0): the network then learns
// how the dancer moves across the floor, not where in the room each training take stood.
torch::Tensor shifted_on_floor(const torch::Tensor& seq, const LossSetup& s, torch::Generator& gen) {
  const int64_t B = seq.size(0), P = seq.size(2) / 3;
  auto [a, b] = horizontal_axes(s.pipeline.up);
  torch::Tensor r = torch::rand({B, 2}, gen) - 0.5;  // (B, 2)
  torch::Tensor off = torch::zeros({B, 1, 1, 3});
  off.select(3, a).copy_(r.select(1, 0).view({B, 1, 1}));
  off.select(3, b).copy_(r.select(1, 1).view({B, 1, 1}));
  torch::Tensor moves = torch::ones({1, 1, P, 1});
  for (int p : s.pipeline.static_points) moves[0][0][p][0] = 0.0f;
  off = (off * moves).to(seq.device());  // (B, 1, P, 3)
  return (seq.view({B, seq.size(1), P, 3}) + off).view(seq.sizes());
}

// Parallel scheduled sampling: a no-grad pass predicts every frame from the ones before it;
// frames 1.. of x are then replaced, each with probability options.rnn.self_feed, by that
// prediction. x (B, T, Dm) -> (B, T, Dm).
torch::Tensor self_fed(const Network& net, const LossSetup& s, const torch::Tensor& x,
                       torch::Generator& gen) {
  const double p = s.options.rnn.self_feed;
  if (p <= 0 || x.size(1) < 2) return x;
  const int64_t B = x.size(0), T = x.size(1), D = x.size(2);
  torch::Tensor predicted;
  {
    torch::NoGradGuard no_grad;
    predicted = mdn_likely_mean(net.rnn->forward(x)).narrow(-1, 0, D);  // (B, T, D): frame t+1
  }
  torch::Tensor pick = (torch::rand({B, T - 1, 1}, gen) < p).to(x.device());  // (B, T-1, 1)
  torch::Tensor tail = torch::where(pick, predicted.narrow(1, 0, T - 1), x.narrow(1, 1, T - 1));
  return torch::cat({x.narrow(1, 0, 1), tail}, 1);
}

// x (B, ..., D) with a random half of its B items mirrored (enable_mirror); x as it is when
// mirroring is off. Its own generator, so that turning it on leaves the other draws alone.
torch::Tensor mirrored_half(const torch::Tensor& x, const LossSetup& s, uint64_t seed, long long step) {
  if (!s.mirror_index.defined()) return x;
  auto gen = step_generator(seed ^ 0x5DEECE66Dull, step);
  std::vector<int64_t> shape(x.dim(), 1);
  shape[0] = x.size(0);
  torch::Tensor flip = (torch::rand({x.size(0)}, gen) < 0.5).view(shape).to(x.device());
  return torch::where(flip, mirror_windows(x, s), x);
}

// (B, W, D) windows -> (B, L, D) phrases, each replayed at its own speed in [1/w, w]
// (log-uniform).
torch::Tensor time_warped(const torch::Tensor& windows, int64_t L, double w, torch::Generator& gen) {
  torch::Tensor speed = torch::exp((torch::rand({windows.size(0)}, gen) * 2 - 1) * std::log(w));
  return replay_at_speed(windows, L, speed);
}

// RNN on sliding windows: context (B, m, D), target the next n frames flattened (B, n*D).
// With a generator, the context is self-fed (training); without, it is the data (validation).
torch::Tensor rnn_window_nll(const Network& net, const LossSetup& s, const torch::Tensor& seq_in,
                             torch::Generator* gen = nullptr) {
  const int64_t m = s.options.rnn.lookback, n = s.options.rnn.predict, B = seq_in.size(0);
  torch::Tensor seq = gen && travels(s) ? shifted_on_floor(seq_in, s, *gen) : seq_in;
  torch::Tensor x = seq.narrow(1, 0, m);                         // (B, m, D)
  if (gen) x = self_fed(net, s, x, *gen);
  torch::Tensor target = seq.narrow(1, m, n).reshape({B, -1});   // (B, n*D)
  MdnParams p = net.rnn->forward(x);
  MdnParams last{p.logits.select(1, m - 1), p.means.select(1, m - 1), p.log_sigma.select(1, m - 1)};
  return mdn_nll(last, target) / double(n);  // (B) per predicted frame
}

// The negative ELBO per frame: the reconstruction term (the Gaussian decoder's Σ_{t,d}
// (x̂ - x)² / 2σ_x² over the phrase, or vae_reconstruction_nll's distance), plus beta ·
// Σ_z max(KL_z, free_bits) with KL_z averaged over the batch, both divided by L so that the
// number reads per frame whatever the phrase length.
torch::Tensor vae_elbo(const torch::Tensor& recon, const torch::Tensor& x, const torch::Tensor& mu,
                       const torch::Tensor& logvar, const LossSetup& s, double beta,
                       double free_bits) {
  const double sx = vae_recon_sigma_canonical(s.options.seq_vae, s.pipeline);
  const double L = double(x.size(1));
  torch::Tensor rec = vae_reconstruction_nll(s.options.seq_vae, recon, x, sx).mean();  // ()
  torch::Tensor kl_z = vae_kl(mu, logvar).mean(0);                                    // (Z)
  if (free_bits > 0) kl_z = kl_z.clamp_min(free_bits);
  return (rec + beta * kl_z.sum()) / L;
}

}  // namespace

torch::Tensor played_backwards(const torch::Tensor& x, double fraction, uint64_t seed, long long step) {
  auto gen = step_generator(seed ^ 0xC2B2AE3D27D4EB4Full, step);  // its own: other draws stay
  torch::Tensor back = (torch::rand({x.size(0)}, gen) < fraction).view({x.size(0), 1, 1});
  return torch::where(back.to(x.device()), x.flip({1}), x);  // (B, L, D)
}

torch::Tensor with_noise(const torch::Tensor& x, double sd, uint64_t seed, long long step) {
  auto gen = step_generator(seed ^ 0x9E3779B97F4A7C15ull, step);
  return x + sd * torch::randn(x.sizes(), gen).to(x.device());
}

torch::Tensor training_loss(const Network& net, const LossSetup& s, const torch::Tensor& data,
                            const torch::Tensor& starts, uint64_t seed, long long step) {
  const ModelOptions& o = s.options;
  const int64_t B = starts.size(0);
  switch (o.family) {
    case Family::Rnn: {
      auto gen = step_generator(seed, step);
      if (o.rnn.mode == RnnMode::Windows) {
        torch::Tensor windows = gather_windows(data, starts, o.rnn.lookback + o.rnn.predict);
        return rnn_window_nll(net, s, mirrored_half(windows, s, seed, step), &gen).mean();
      }
      const int64_t T = o.rnn.chunk, n = o.rnn.predict;
      torch::Tensor seq = mirrored_half(gather_windows(data, starts, T + n), s, seed, step);  // (B, T+n, D)
      if (travels(s)) seq = shifted_on_floor(seq, s, gen);
      torch::Tensor x = self_fed(net, s, seq.narrow(1, 0, T), gen);  // (B, T, D)
      // Target at step t: frames t+1 .. t+n, flattened.        (B, T, n*D)
      torch::Tensor target = seq.narrow(1, 1, T + n - 1).unfold(1, n, 1).transpose(2, 3).reshape({B, T, -1});
      return (mdn_nll(net.rnn->forward(x), target) / double(n)).mean();
    }
    case Family::PoseAe: {
      torch::Tensor x = mirrored_half(data.index_select(0, starts), s, seed, step);  // (B, D)
      if (o.pose_ae.offset_augment > 0) {
        auto gen = step_generator(seed, step);
        torch::Tensor r = torch::rand({B, 2}, gen).to(x.device()) * o.pose_ae.offset_augment;  // (B, 2)
        auto [a, b] = horizontal_axes(s.pipeline.up);
        torch::Tensor off = torch::zeros({B, 3}, x.options());
        off.select(1, a).copy_(r.select(1, 0));
        off.select(1, b).copy_(r.select(1, 1));
        x = (x.view({B, -1, 3}) + off.unsqueeze(1)).view({B, -1});  // (B, P*3)
      }
      if (o.pose_ae.augment) {
        // Per pose: a turn about the up axis and a stretch along and across it. Rotation
        // matrices (B, 3, 3) built from the angles, applied as (B, P, 3) x (B, 3, 3)^T.
        auto gen = step_generator(seed ^ 0xA5A5A5A5ull, step);
        torch::Tensor theta = torch::rand({B}, gen) * (2.0 * M_PI);                 // (B)
        torch::Tensor stretch = 0.9 + 0.2 * torch::rand({B, 2}, gen);              // (B, 2)
        auto [a, b] = horizontal_axes(s.pipeline.up);
        const int64_t u = 3 - a - b;
        torch::Tensor rot = torch::zeros({B, 3, 3});
        torch::Tensor c = theta.cos(), sn = theta.sin();
        torch::Tensor across = stretch.select(1, 0), along = stretch.select(1, 1);
        rot.select(1, a).select(1, a).copy_(c * across);
        rot.select(1, a).select(1, b).copy_(-sn * across);
        rot.select(1, b).select(1, a).copy_(sn * across);
        rot.select(1, b).select(1, b).copy_(c * across);
        rot.select(1, u).select(1, u).copy_(along);
        x = torch::bmm(x.view({B, -1, 3}), rot.to(x.device()).transpose(1, 2)).reshape({B, -1});
      }
      return torch::mse_loss(net.pose_ae->forward(x), x);
    }
    case Family::SeqVae: {
      const int64_t L = o.seq_vae.seq_len;
      auto gen = step_generator(seed, step);
      torch::Tensor x = o.seq_vae.time_warp > 1.0
                            ? time_warped(gather_windows(data, starts, time_warped_window(o.seq_vae)),
                                          L, o.seq_vae.time_warp, gen)
                            : gather_windows(data, starts, L);  // (B, L, D)
      x = mirrored_half(x, s, seed, step);
      if (o.seq_vae.time_reverse > 0) x = played_backwards(x, o.seq_vae.time_reverse, seed, step);
      if (o.seq_vae.rotate) {
        const double theta = torch::rand({1}, gen).item<double>() * 2.0 * M_PI;
        // (B, L, P, 3) x (3, 3)^T: every point rotated about the up axis through the origin.
        x = torch::matmul(x.view({B, L, -1, 3}), up_rotation(s.pipeline.up, theta).to(x.device()).t())
                .reshape({B, L, -1});
      }
      // What the encoder reads; the loss compares the decoder's output with the clean x.
      torch::Tensor seen =
          o.seq_vae.input_noise_mm > 0
              ? with_noise(x, vae_mm_canonical(o.seq_vae.input_noise_mm, s.pipeline), seed, step)
              : x;
      auto [mu, logvar] = net.seq_vae->encode(seen);                        // (B, Z)
      torch::Tensor eps = torch::randn(mu.sizes(), gen).to(mu.device());
      torch::Tensor z = mu + torch::exp(0.5 * logvar) * eps;
      torch::Tensor recon = net.seq_vae->decode(z, L);                      // (B, L, D)
      if (o.seq_vae.loss == "elbo")
        return vae_elbo(recon, x, mu, logvar, s, vae_beta_at(o.seq_vae, step, s.total_steps),
                        o.seq_vae.free_bits);
      double res = vae_resolution_canonical(o.seq_vae, s.pipeline);
      torch::Tensor mse = torch::mse_loss(recon, x) / (res * res);
      torch::Tensor kl = vae_kl(mu, logvar).sum(1).mean();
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
      // Validation: the full KL (no warm-up, no floor), so that numbers compare across steps.
      if (o.seq_vae.loss == "elbo")
        return vae_elbo(net.seq_vae->decode(mu, L), x, mu, logvar, s, o.seq_vae.beta, 0.0);
      double res = vae_resolution_canonical(o.seq_vae, s.pipeline);
      torch::Tensor mse = torch::mse_loss(net.seq_vae->decode(mu, L), x) / (res * res);
      torch::Tensor kl = vae_kl(mu, logvar).sum(1).mean();
      return mse + o.seq_vae.kl_weight * kl;
    }
  }
  return {};
}

}  // namespace choreo

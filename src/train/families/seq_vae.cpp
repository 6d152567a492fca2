// The sequence VAE (models/seq_vae.h): whole phrases, augmented by replay speed, mirror,
// reversal, turns and input noise, trained on the negative ELBO (or the older MSE + KL), scored
// by how closely the phrase it infers gives the phrase back; it stores where the training
// phrases lie in its latent space, the units σ is measured in.
#include "train/families/family_training.h"

#include <cmath>

#include "models/seq_vae.h"

namespace choreo {

namespace {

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

// (B, W, D) windows -> (B, L, D) phrases, each replayed at its own speed in [1/w, w]
// (log-uniform).
torch::Tensor time_warped(const torch::Tensor& windows, int64_t L, double w, torch::Generator& gen) {
  torch::Tensor speed = torch::exp((torch::rand({windows.size(0)}, gen) * 2 - 1) * std::log(w));
  return replay_at_speed(windows, L, speed);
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

torch::Tensor train_loss(const Network& net, const LossSetup& s, const torch::Tensor& data,
                         const torch::Tensor& starts, uint64_t seed, long long step) {
  const ModelOptions& o = s.options;
  const int64_t B = starts.size(0);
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

torch::Tensor val_loss(const Network& net, const LossSetup& s, const torch::Tensor& data,
                       const torch::Tensor& starts) {
  const ModelOptions& o = s.options;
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

// The latent vary and the studio would use (infer), and for a refining model the encoder's own
// beside it.
void score(const EvalData& d, const torch::Tensor& st, EvalSums& sums) {
  const ModelImpl& m = d.model;
  const SeqVaeOptions& v = m.meta.options.seq_vae;
  const int64_t L = v.seq_len;
  torch::Tensor x = gather_windows(d.canonical, st, L);  // (B, L, D)
  auto [guess, logvar] = m.net.seq_vae->encode(x);
  if (v.refine_steps > 0) {
    sums.encoder_point_error += point_error_sum(m.net.seq_vae->decode(guess, L), x).item<double>();
    sums.encoder_scored = true;
  }
  torch::Tensor mu =
      m.net.seq_vae->refine(x, guess, logvar, vae_recon_sigma_canonical(v, m.meta.pipeline));
  sums.point_error += point_error_sum(m.net.seq_vae->decode(mu, L), x).item<double>();
  sums.frames += st.size(0) * L;
}

// The latent space as the dancer's phrases fill it, per unit over (up to 1024 evenly spaced)
// training phrases: the mean of μ and the standard deviation of z (the spread of μ and the
// posterior's own variance together). Generation measures σ in these units, so that "1σ" is one
// standard deviation of real phrases whatever the KL weight made of the prior; a unit whose μ
// barely varies (std < 0.01) is inactive.
LatentStats latent_stats(const Network& net, const ModelOptions& o, const torch::Tensor& data,
                         const torch::Tensor& train_starts) {
  torch::NoGradGuard no_grad;
  auto module = net.module();
  module->eval();
  const int64_t n = std::min<int64_t>(train_starts.size(0), 1024);
  torch::Tensor pick = torch::linspace(0, double(train_starts.size(0) - 1), n).to(torch::kInt64);
  torch::Tensor starts = train_starts.index_select(0, pick.to(train_starts.device()));
  std::vector<torch::Tensor> mus, variances;
  for (int64_t i = 0; i < n; i += 256) {
    torch::Tensor s = starts.narrow(0, i, std::min<int64_t>(256, n - i));
    auto [mu_i, logvar_i] = net.seq_vae->encode(gather_windows(data, s, o.seq_vae.seq_len));
    mus.push_back(mu_i);
    variances.push_back(logvar_i.exp());
  }
  module->train();
  torch::Tensor mu = torch::cat(mus, 0).to(torch::kCPU);  // (n, Z)
  // The aggregate posterior's spread: Var z = Var E[z|x] + E Var[z|x] (total variance).
  torch::Tensor spread = n > 1 ? mu.std(0) : torch::zeros({mu.size(1)});
  torch::Tensor total = (spread.square() + torch::cat(variances, 0).to(torch::kCPU).mean(0)).sqrt();
  torch::Tensor mean = mu.mean(0);
  LatentStats stats;
  stats.mean.assign(mean.data_ptr<float>(), mean.data_ptr<float>() + mean.numel());
  stats.std.assign(total.data_ptr<float>(), total.data_ptr<float>() + total.numel());
  stats.mu_std.assign(spread.data_ptr<float>(), spread.data_ptr<float>() + spread.numel());
  for (float v : stats.mu_std) stats.active_units += v > 0.01f;
  for (float& v : stats.std) v = std::max(v, 1e-3f);
  for (float& v : stats.mu_std) v = std::max(v, 1e-3f);
  stats.phrases = n;
  return stats;
}

// lr, or with lr_end < 1 a half cosine from lr at the first step down to lr * lr_end at the
// last: a function of the step alone, so that --resume carries on along the same curve.
double lr_at(const ModelOptions& o, long long step, long long total_steps) {
  const double lr = o.seq_vae.lr;
  if (o.seq_vae.lr_end >= 1.0 || total_steps <= 1) return lr;
  const double t = std::min(1.0, double(step) / double(total_steps - 1));
  return lr * (o.seq_vae.lr_end + (1.0 - o.seq_vae.lr_end) * 0.5 * (1.0 + std::cos(M_PI * t)));
}

// An LSTM's recurrent product 2·B·4H·H per timestep, or a conv VAE's widest convolution: the
// decoder's last width-5 one, H -> H channels over all B·L frames of the batch (the encoder's
// first reads D channels, fewer for any body).
double step_gemm_mflop(const ModelOptions& o, int dims) {
  const SeqVaeOptions& v = o.seq_vae;
  const double h = v.hidden;
  if (v.arch == "lstm") return 2.0 * v.batch * 4.0 * h * h / 1e6;
  const double frames = double(v.batch) * v.seq_len;
  return 2.0 * frames * h * 5.0 * std::max(h, double(dims)) / 1e6;
}

}  // namespace

// extern: named by train/families/families.cpp.
extern const FamilyTraining kSeqVaeTraining = {
    .family = Family::SeqVae,
    .epochs = [](const ModelOptions& o) { return o.seq_vae.epochs; },
    .batch = [](const ModelOptions& o) { return o.seq_vae.batch; },
    .lr_at = lr_at,
    // A phrase replayed faster reads more frames: (l - 1) * time_warp + 1 of them. Validated on
    // phrases at their own speed.
    .windows =
        [](const ModelOptions& o) {
          return TrainingWindows{time_warped_window(o.seq_vae), o.seq_vae.stride, o.seq_vae.seq_len,
                                 o.seq_vae.seq_len};
        },
    .frames_per_window = [](const ModelOptions& o) -> long long { return o.seq_vae.seq_len; },
    .step_gemm_mflop = step_gemm_mflop,
    .training_loss = train_loss,
    .validation_loss = val_loss,
    .score = score,
    .guards_gradient_spikes = true,
    .weight_decay = [](const ModelOptions& o) { return o.seq_vae.weight_decay; },
    .latent_stats = latent_stats,
};

}  // namespace choreo

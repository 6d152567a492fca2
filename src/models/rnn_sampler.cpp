#include "models/rnn_sampler.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "models/lstm_pack.h"
#include "models/mdn.h"
#include "motion/error.h"

namespace choreo {

RnnSampler::RnnSampler(const LstmMdnImpl& net)
    : lstm_(pack_lstm(net.lstm)),
      dims_(int(net.dims)),
      predict_(net.options.predict),
      mixtures_(int(net.head->mixtures)),
      hidden_(lstm_.hidden_size()),
      outputs_(int(net.head->outputs)),
      per_dim_sigma_(net.head->per_dim_sigma),
      residual_(net.options.residual) {
  torch::NoGradGuard no_grad;
  head_w_ = net.head->proj->weight.detach().to(torch::kCPU, torch::kFloat32).contiguous().clone();
  head_b_ = net.head->proj->bias.detach().to(torch::kCPU, torch::kFloat32).contiguous().clone();
  head_wt_ = head_w_.t();
  reset(1);
}

void RnnSampler::reset(int batch) {
  lstm_.reset(batch);
  if (batch != batch_) {
    y_ = torch::empty({batch, head_w_.size(0)}, torch::kFloat32);
    batch_ = batch;
  }
  last_x_.assign(size_t(batch) * dims_, 0.0f);
}

void RnnSampler::feed(const float* x) {
  torch::NoGradGuard no_grad;
  if (residual_) std::memcpy(last_x_.data(), x, sizeof(float) * last_x_.size());
  const float* h = lstm_.step(x);
  torch::Tensor ht = torch::from_blob(const_cast<float*>(h), {batch_, hidden_}, torch::kFloat32);
  if (batch_ == 1) {
    auto y = y_.view({-1});
    at::addmv_out(y, head_b_, head_w_, ht.view({-1}));
  } else {
    at::addmm_out(y_, head_b_, ht, head_wt_);
  }
}

void RnnSampler::sample(const MdnSampling& s, std::vector<std::mt19937_64>& rngs, float* out) {
  const int K = mixtures_, O = outputs_;
  const int row = int(y_.size(1));
  const float* y = y_.data_ptr<float>();
  std::normal_distribution<float> normal(0.0f, 1.0f);
  const float rho = std::clamp(s.smoothness, 0.0f, 0.999f), fresh = std::sqrt(1.0f - rho * rho);
  // Two AR(1) stages in a row, the second reading the first: the noise then drifts smoothly
  // (its changes are themselves correlated), not only slowly. One stage moves each frame by a
  // fresh √(1-ρ²) kick, which the figure shows as jerk (Bandai-Namco: jerk 3.0x real at speed
  // 0.48x; two stages: 1.2x at 0.60x). The second stage's variance is (1+ρ²)/(1-ρ²) times its
  // input's; `unit` brings it back to 1, so every frame is still a fair draw from the mixture.
  const float unit = std::sqrt((1.0f - rho * rho) / (1.0f + rho * rho));
  const size_t per_take = size_t(O + 1);
  if (noise_batch_ != batch_) {  // a stationary start: every value already at its own variance
    noise_.resize(size_t(batch_) * per_take * 2);
    for (int b = 0; b < batch_; ++b)
      for (size_t i = 0; i < per_take; ++i) {
        noise_[(size_t(b) * 2) * per_take + i] = normal(rngs[b]);
        noise_[(size_t(b) * 2 + 1) * per_take + i] = normal(rngs[b]) / unit;
      }
    noise_batch_ = batch_;
  }
  // The next N(0, 1) value of take b's noise channel i (O Gaussian values, then the pick).
  auto draw = [&](int b, int i) {
    float& first = noise_[(size_t(b) * 2) * per_take + size_t(i)];
    float& second = noise_[(size_t(b) * 2 + 1) * per_take + size_t(i)];
    first = rho * first + fresh * normal(rngs[b]);
    second = rho * second + fresh * first;
    return second * unit;
  };
  std::vector<double> w(K);
  for (int b = 0; b < batch_; ++b) {
    const float* yb = y + size_t(b) * row;
    const float* logits = yb;
    const float* means = yb + K;
    const float* log_sigma = yb + K + size_t(K) * O;
    // The most likely component, and the tempered weights to pick one by.
    int k = int(std::max_element(logits, logits + K) - logits);
    if (!s.mean && s.temperature > 0.0f) {
      const float pick_noise = draw(b, O);
      double total = 0;
      for (int i = 0; i < K; ++i) total += w[i] = std::exp(double(logits[i] - logits[k]) / s.temperature);
      // The pick's uniform number is Φ(ε): correlated ε keeps a take on its component while the
      // weights allow it, instead of hopping between component means frame by frame.
      double r = 0.5 * std::erfc(-double(pick_noise) / std::sqrt(2.0)) * total;
      int pick = K - 1;
      for (int i = 0; i < K; ++i) {
        r -= w[i];
        if (r < 0) {
          pick = i;
          break;
        }
      }
      k = pick;
    }
    const float* mu = means + size_t(k) * O;
    float* ob = out + size_t(b) * O;
    std::memcpy(ob, mu, sizeof(float) * O);
    if (residual_) {  // the head's means are offsets from the frame fed last
      const float* xb = &last_x_[size_t(b) * dims_];
      for (int o = 0; o < O; ++o) ob[o] += xb[o % dims_];
    }
    if (s.mean || s.sigma_scale == 0.0f) continue;
    auto sigma_of = [&](int o) {
      const float ls = per_dim_sigma_ ? log_sigma[size_t(k) * O + o] : log_sigma[k];
      return std::exp(std::clamp(ls, float(kMinLogSigma), float(kMaxLogSigma)));
    };
    for (int o = 0; o < O; ++o) {
      ob[o] += s.sigma_scale * sigma_of(o) * draw(b, o);
    }
  }
}

std::vector<float> RnnSampler::rollout(const float* seed, int batch, int seed_frames, int frames,
                                       int lookback, bool stateful, const MdnSampling& s,
                                       std::vector<std::mt19937_64>& rngs,
                                       const Constrain& constrain) {
  if (seed_frames < 1) throw_bad_argument("RNN rollout: the seed needs at least one frame");
  if (int(rngs.size()) < batch) throw_bad_argument("RNN rollout: one random generator per take");
  const int D = dims_, n = predict_;
  // history (B, S + produced, Dm), kept whole: every window reads from it.
  const int total = seed_frames + frames + n;
  std::vector<float> history(size_t(batch) * total * D);
  for (int b = 0; b < batch; ++b)
    std::memcpy(&history[size_t(b) * total * D], seed + size_t(b) * seed_frames * D,
                sizeof(float) * seed_frames * D);
  std::vector<float> x(size_t(batch) * D), block(size_t(batch) * n * D);
  auto feed_frame = [&](int t) {
    for (int b = 0; b < batch; ++b)
      std::memcpy(&x[size_t(b) * D], &history[(size_t(b) * total + t) * D], sizeof(float) * D);
    feed(x.data());
  };
  reset(batch);
  int have = seed_frames;
  if (stateful)
    for (int t = 0; t < seed_frames; ++t) feed_frame(t);
  while (have < seed_frames + frames) {
    if (!stateful) {
      reset(batch);
      const int from = std::max(0, have - lookback);
      for (int t = from; t < have; ++t) feed_frame(t);
    }
    sample(s, rngs, block.data());  // (B, n, Dm)
    if (constrain) constrain(block.data(), batch * n);
    for (int b = 0; b < batch; ++b)
      std::memcpy(&history[(size_t(b) * total + have) * D], &block[size_t(b) * n * D],
                  sizeof(float) * n * D);
    if (stateful && have + n < seed_frames + frames)  // the last block needs no proposal after it
      for (int t = have; t < have + n; ++t) feed_frame(t);
    have += n;
  }
  std::vector<float> out(size_t(batch) * frames * D);
  for (int b = 0; b < batch; ++b)
    std::memcpy(&out[size_t(b) * frames * D], &history[(size_t(b) * total + seed_frames) * D],
                sizeof(float) * frames * D);
  return out;
}

}  // namespace choreo

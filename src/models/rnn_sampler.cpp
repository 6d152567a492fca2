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
    if (s.mean || (s.sigma_scale == 0.0f && s.dim_scale.empty())) continue;
    auto sigma_of = [&](int o) {
      const float ls = per_dim_sigma_ ? log_sigma[size_t(k) * O + o] : log_sigma[k];
      return std::exp(std::clamp(ls, float(kMinLogSigma), float(kMaxLogSigma)));
    };
    const bool per_dim = s.dim_scale.size() == size_t(dims_);
    for (int o = 0; o < O; ++o) {
      const float scale = per_dim ? s.dim_scale[size_t(o % dims_)] : s.sigma_scale;
      ob[o] += scale * sigma_of(o) * draw(b, o);
    }
  }
}

void RnnSampler::feed_window_rows(int from, int to) {
  const int D = dims_;
  std::vector<float> x(size_t(batch_) * D);
  for (int t = from; t < to; ++t) {
    for (int b = 0; b < batch_; ++b)
      std::memcpy(&x[size_t(b) * D], &window_[(size_t(b) * capacity_ + t) * D], sizeof(float) * D);
    feed(x.data());
  }
}

void RnnSampler::begin(const float* seed, int batch, int seed_frames, int lookback,
                       bool stateful, bool fresh_noise) {
  if (seed_frames < 1) throw_bad_argument("RNN rollout: the seed needs at least one frame");
  if (batch < 1) throw_bad_argument("RNN rollout: at least one take");
  const int D = dims_;
  lookback_ = std::max(1, lookback);
  stateful_ = stateful;
  // A proposal reads at most lookback frames, and a block of n must fit to be fed.
  capacity_ = std::max(lookback_, predict_);
  reset(batch);
  if (fresh_noise) restart_noise();
  window_.assign(size_t(batch) * capacity_ * D, 0.0f);
  window_rows_ = std::min(seed_frames, capacity_);
  for (int b = 0; b < batch; ++b)
    std::memcpy(&window_[size_t(b) * capacity_ * D],
                seed + (size_t(b) * seed_frames + (seed_frames - window_rows_)) * D,
                sizeof(float) * window_rows_ * D);
  unfed_ = 0;
  kept_.clear();
  proposed_ = false;
  if (stateful) {  // the whole seed, not only its last window: the state carries all of it
    std::vector<float> x(size_t(batch) * D);
    for (int t = 0; t < seed_frames; ++t) {
      for (int b = 0; b < batch; ++b)
        std::memcpy(&x[size_t(b) * D], seed + (size_t(b) * seed_frames + t) * D, sizeof(float) * D);
      feed(x.data());
    }
  }
}

void RnnSampler::next(const MdnSampling& s, std::vector<std::mt19937_64>& rngs, float* out,
                      const Constrain& constrain) {
  if (window_rows_ < 1) throw_bad_argument("RNN rollout: next() before begin()");
  if (int(rngs.size()) < batch_) throw_bad_argument("RNN rollout: one random generator per take");
  const int D = dims_, n = predict_;
  if (proposed_) {
    proposed_ = false;
  } else if (stateful_) {
    feed_window_rows(window_rows_ - unfed_, window_rows_);
  } else {
    reset(batch_);
    feed_window_rows(std::max(0, window_rows_ - lookback_), window_rows_);
  }
  if (max_kept_ > 0) {
    if (kept_.size() == max_kept_) kept_.erase(kept_.begin());
    Proposal p;
    p.y.assign(y_.data_ptr<float>(), y_.data_ptr<float>() + y_.numel());
    p.last_x = last_x_;
    p.window = window_;
    p.window_rows = window_rows_;
    if (stateful_) {
      const size_t state = size_t(lstm_.layers()) * batch_ * hidden_;
      p.h.resize(state);
      p.c.resize(state);
      lstm_.get_state(p.h.data(), p.c.data());
    }
    kept_.push_back(std::move(p));
  }
  sample(s, rngs, out);  // (B, n, Dm)
  if (constrain) constrain(out, batch_ * n);
  // Slide the window by n (it holds max(lookback, n) frames) and append the block.
  const int keep = std::min(window_rows_, capacity_ - n);
  for (int b = 0; b < batch_; ++b) {
    float* w = &window_[size_t(b) * capacity_ * D];
    std::memmove(w, w + size_t(window_rows_ - keep) * D, sizeof(float) * keep * D);
    std::memcpy(w + size_t(keep) * D, out + size_t(b) * n * D, sizeof(float) * n * D);
  }
  window_rows_ = keep + n;
  unfed_ = n;
}

bool RnnSampler::rewind(int blocks) {
  if (blocks <= 0) return true;
  if (size_t(blocks) > kept_.size()) return false;
  kept_.resize(kept_.size() - size_t(blocks - 1));
  Proposal& p = kept_.back();
  std::copy(p.y.begin(), p.y.end(), y_.data_ptr<float>());
  last_x_ = std::move(p.last_x);
  window_ = std::move(p.window);
  window_rows_ = p.window_rows;
  if (stateful_) lstm_.set_state(p.h.data(), p.c.data());
  unfed_ = 0;  // the state is the one the proposal was made from: everything before it was fed
  kept_.pop_back();
  proposed_ = true;
  return true;
}

std::vector<float> RnnSampler::rollout(const float* seed, int batch, int seed_frames, int frames,
                                       int lookback, bool stateful, const MdnSampling& s,
                                       std::vector<std::mt19937_64>& rngs,
                                       const Constrain& constrain) {
  if (int(rngs.size()) < batch) throw_bad_argument("RNN rollout: one random generator per take");
  begin(seed, batch, seed_frames, lookback, stateful);
  const int D = dims_, n = predict_;
  const int blocks = (frames + n - 1) / n;
  std::vector<float> block(size_t(batch) * n * D), out(size_t(batch) * frames * D);
  for (int k = 0; k < blocks; ++k) {
    next(s, rngs, block.data(), constrain);
    const int take = std::min(n, frames - k * n);
    for (int b = 0; b < batch; ++b)
      std::memcpy(&out[(size_t(b) * frames + size_t(k) * n) * D], &block[size_t(b) * n * D],
                  sizeof(float) * take * D);
  }
  return out;
}

}  // namespace choreo

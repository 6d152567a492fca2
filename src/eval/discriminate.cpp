#include "eval/discriminate.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "motion/error.h"
#include "preprocess/axes.h"
#include "preprocess/facing.h"
#include "preprocess/resample.h"

namespace choreo {
namespace {

// Rows of 8 × points features, one per window of the take (none when it is shorter than one).
std::vector<std::vector<float>> window_features(const Motion& original, const DiscriminateOptions& o) {
  const Motion m = original.fps == o.fps ? original : resample(original, o.fps);
  const FacingGroups groups = require_facing_groups(m, "a discriminated take");
  const std::vector<float> yaw = facing_yaws(m, groups.left, groups.right);
  const auto [a, b] = rotation_plane(m.up);
  const int P = m.points, W = std::max(3, int(std::lround(o.window_seconds * o.fps)));
  const int stride = std::max(1, int(std::lround(o.stride_seconds * o.fps)));
  std::vector<std::vector<float>> rows;
  std::vector<float> q(size_t(W) * P * 3);
  for (int s = 0; s + W <= m.frames; s += stride) {
    double ca = 0, cb = 0;
    for (int f = s; f < s + W; ++f)
      for (const std::vector<int>* side : {&groups.left, &groups.right})
        for (int p : *side) ca += m.at(f, p)[a], cb += m.at(f, p)[b];
    const double n = double(W) * double(groups.left.size() + groups.right.size());
    ca /= n, cb /= n;
    const double turn = -yaw[s + W / 2], c = std::cos(turn), sn = std::sin(turn);
    for (int f = 0; f < W; ++f)
      for (int p = 0; p < P; ++p) {
        float* x = &q[(size_t(f) * P + p) * 3];
        std::copy_n(m.at(s + f, p), 3, x);
        x[a] -= float(ca);
        x[b] -= float(cb);
        rotate_point_about_up(x, m.up, c, sn);
      }
    std::vector<float> row(size_t(8) * P, 0.0f);
    for (int p = 0; p < P; ++p) {
      double mean[3] = {0, 0, 0}, sq[3] = {0, 0, 0}, speed = 0, accel = 0;
      for (int f = 0; f < W; ++f)
        for (int k = 0; k < 3; ++k) {
          const double v = q[(size_t(f) * P + p) * 3 + k];
          mean[k] += v / W, sq[k] += v * v / W;
        }
      for (int f = 1; f < W; ++f) {
        double d = 0, dd = 0;
        for (int k = 0; k < 3; ++k) {
          const double x1 = q[(size_t(f) * P + p) * 3 + k], x0 = q[(size_t(f - 1) * P + p) * 3 + k];
          d += (x1 - x0) * (x1 - x0);
          if (f + 1 < W) {
            const double x2 = q[(size_t(f + 1) * P + p) * 3 + k];
            dd += (x2 - 2 * x1 + x0) * (x2 - 2 * x1 + x0);
          }
        }
        speed += std::sqrt(d) * o.fps / (W - 1);
        if (f + 1 < W) accel += std::sqrt(dd) * o.fps * o.fps / (W - 2);
      }
      for (int k = 0; k < 3; ++k) {
        row[size_t(p) * 3 + k] = float(mean[k]);
        row[size_t(3 * P) + p * 3 + k] = float(std::sqrt(std::max(0.0, sq[k] - mean[k] * mean[k])));
      }
      row[size_t(6 * P) + p] = float(speed);
      row[size_t(7 * P) + p] = float(accel);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

struct Sample {
  std::vector<float> x;
  int label = 0;  // 1 generated, 0 real
};

// One hidden layer of tanh units and a logistic output, trained by Adam on the class-weighted
// cross-entropy; plain loops (a few thousand windows of a few hundred features).
class Mlp {
 public:
  Mlp(int inputs, int hidden, uint64_t seed) : d_(inputs), h_(hidden), rng_(seed) {
    w1_.resize(size_t(h_) * d_), b1_.assign(h_, 0.0), w2_.resize(h_), b2_ = 0.0;
    std::uniform_real_distribution<double> u1(-std::sqrt(6.0 / (d_ + h_)), std::sqrt(6.0 / (d_ + h_)));
    std::uniform_real_distribution<double> u2(-std::sqrt(6.0 / (h_ + 1)), std::sqrt(6.0 / (h_ + 1)));
    for (double& w : w1_) w = u1(rng_);
    for (double& w : w2_) w = u2(rng_);
  }

  double predict(const std::vector<float>& x, std::vector<double>* hidden = nullptr) const {
    std::vector<double> hh(h_);
    double z = b2_;
    for (int j = 0; j < h_; ++j) {
      double s = b1_[j];
      const double* w = &w1_[size_t(j) * d_];
      for (int i = 0; i < d_; ++i) s += w[i] * x[i];
      hh[j] = std::tanh(s);
      z += w2_[j] * hh[j];
    }
    if (hidden) *hidden = std::move(hh);
    return 1.0 / (1.0 + std::exp(-z));
  }

  void train(const std::vector<Sample>& data, int epochs) {
    std::vector<size_t> order(data.size());
    std::iota(order.begin(), order.end(), 0);
    double n1 = 0;
    for (const Sample& s : data) n1 += s.label;
    const double w_pos = data.size() / (2.0 * std::max(1.0, n1)), w_neg = data.size() / (2.0 * std::max(1.0, data.size() - n1));
    const size_t params = w1_.size() + b1_.size() + w2_.size() + 1;
    std::vector<double> m(params, 0.0), v(params, 0.0), g(params, 0.0);
    const double lr = 3e-3, beta1 = 0.9, beta2 = 0.999, decay = 1e-4;
    long long t = 0;
    const size_t batch = 32;
    std::vector<double> hh;
    for (int e = 0; e < epochs; ++e) {
      std::shuffle(order.begin(), order.end(), rng_);
      for (size_t start = 0; start < order.size(); start += batch) {
        std::fill(g.begin(), g.end(), 0.0);
        const size_t end = std::min(order.size(), start + batch);
        for (size_t k = start; k < end; ++k) {
          const Sample& s = data[order[k]];
          const double p = predict(s.x, &hh);
          const double dz = (p - s.label) * (s.label ? w_pos : w_neg) / double(end - start);
          double* gw1 = &g[0];
          double* gb1 = &g[w1_.size()];
          double* gw2 = &g[w1_.size() + b1_.size()];
          g[params - 1] += dz;
          for (int j = 0; j < h_; ++j) {
            gw2[j] += dz * hh[j];
            const double dh = dz * w2_[j] * (1 - hh[j] * hh[j]);
            gb1[j] += dh;
            double* row = gw1 + size_t(j) * d_;
            for (int i = 0; i < d_; ++i) row[i] += dh * s.x[i];
          }
        }
        ++t;
        const double c1 = 1 - std::pow(beta1, double(t)), c2 = 1 - std::pow(beta2, double(t));
        size_t k = 0;
        auto step = [&](double& w, bool decayed) {
          const double gk = g[k] + (decayed ? decay * w : 0.0);
          m[k] = beta1 * m[k] + (1 - beta1) * gk;
          v[k] = beta2 * v[k] + (1 - beta2) * gk * gk;
          w -= lr * (m[k] / c1) / (std::sqrt(v[k] / c2) + 1e-8);
          ++k;
        };
        for (double& w : w1_) step(w, true);
        for (double& w : b1_) step(w, false);
        for (double& w : w2_) step(w, true);
        step(b2_, false);
      }
    }
  }

 private:
  int d_, h_;
  std::mt19937_64 rng_;
  std::vector<double> w1_, b1_, w2_;
  double b2_ = 0.0;
};

// Balanced accuracy (the mean of each class's share told right): 0.5 is chance whatever the
// classes' sizes.
double balanced_accuracy(const Mlp& net, const std::vector<Sample>& test) {
  double right[2] = {0, 0}, count[2] = {0, 0};
  for (const Sample& s : test) {
    const int said = net.predict(s.x) >= 0.5 ? 1 : 0;
    right[s.label] += said == s.label, count[s.label] += 1;
  }
  return 0.5 * (right[0] / std::max(1.0, count[0]) + right[1] / std::max(1.0, count[1]));
}

struct FoldResult {
  double accuracy = 0;
  std::vector<double> kind_drop, point_drop;
};

FoldResult run_fold(std::vector<Sample> train, std::vector<Sample> test, int points, const DiscriminateOptions& o,
                    bool importance) {
  const int d = int(train.front().x.size());
  std::vector<double> mean(d, 0.0), sd(d, 0.0);
  for (const Sample& s : train)
    for (int i = 0; i < d; ++i) mean[i] += s.x[i] / train.size();
  for (const Sample& s : train)
    for (int i = 0; i < d; ++i) sd[i] += std::pow(s.x[i] - mean[i], 2) / train.size();
  for (double& v : sd) v = std::sqrt(v) > 1e-9 ? std::sqrt(v) : 1.0;
  for (auto* set : {&train, &test})
    for (Sample& s : *set)
      for (int i = 0; i < d; ++i) s.x[i] = float((s.x[i] - mean[i]) / sd[i]);
  Mlp net(d, o.hidden, o.seed);
  net.train(train, o.epochs);
  FoldResult r;
  r.accuracy = balanced_accuracy(net, test);
  if (!importance) return r;
  std::mt19937_64 rng(o.seed + 7);
  auto shuffled_accuracy = [&](const std::vector<int>& columns) {
    std::vector<size_t> perm(test.size());
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), rng);
    std::vector<Sample> shuffled = test;
    for (size_t k = 0; k < test.size(); ++k)
      for (int c : columns) shuffled[k].x[c] = test[perm[k]].x[c];
    return balanced_accuracy(net, shuffled);
  };
  const int P = points;
  for (int kind = 0; kind < 4; ++kind) {
    std::vector<int> cols;
    const int from = kind < 2 ? kind * 3 * P : 6 * P + (kind - 2) * P, to = kind < 2 ? from + 3 * P : from + P;
    for (int c = from; c < to; ++c) cols.push_back(c);
    r.kind_drop.push_back(r.accuracy - shuffled_accuracy(cols));
  }
  for (int p = 0; p < P; ++p) {
    std::vector<int> cols = {3 * p, 3 * p + 1, 3 * p + 2, 3 * P + 3 * p, 3 * P + 3 * p + 1, 3 * P + 3 * p + 2,
                             6 * P + p, 7 * P + p};
    r.point_drop.push_back(r.accuracy - shuffled_accuracy(cols));
  }
  return r;
}

// The windows of each take, by take.
// The windows of each take, by take; a take shorter than one window is left out (it would
// leave a fold without windows).
std::vector<std::vector<std::vector<float>>> take_windows(const std::vector<const Motion*>& takes,
                                                          const DiscriminateOptions& o) {
  std::vector<std::vector<std::vector<float>>> out;
  for (const Motion* t : takes) {
    auto rows = window_features(*t, o);
    if (!rows.empty()) out.push_back(std::move(rows));
  }
  return out;
}

double two_fold(const std::vector<std::vector<std::vector<float>>>& gen,
                const std::vector<std::vector<std::vector<float>>>& real, int points, const DiscriminateOptions& o,
                std::vector<double>* kind_drop, std::vector<double>* point_drop) {
  double accuracy = 0;
  for (int fold = 0; fold < 2; ++fold) {
    std::vector<Sample> train, test;
    for (int side = 0; side < 2; ++side) {
      const auto& takes = side == 0 ? real : gen;
      for (size_t k = 0; k < takes.size(); ++k)
        for (const auto& row : takes[k]) (int(k % 2) == fold ? test : train).push_back({row, side});
    }
    const FoldResult r = run_fold(std::move(train), std::move(test), points, o, kind_drop != nullptr);
    accuracy += r.accuracy / 2;
    if (kind_drop) {
      kind_drop->resize(r.kind_drop.size(), 0.0);
      point_drop->resize(r.point_drop.size(), 0.0);
      for (size_t i = 0; i < r.kind_drop.size(); ++i) (*kind_drop)[i] += r.kind_drop[i] / 2;
      for (size_t i = 0; i < r.point_drop.size(); ++i) (*point_drop)[i] += r.point_drop[i] / 2;
    }
  }
  return accuracy;
}

void require_folds(const std::vector<std::vector<std::vector<float>>>& takes, size_t given, const char* side) {
  if (takes.size() < 2)
    throw_bad_argument(fmt::format("the classifier test needs at least 2 {} takes of 1 s or more (it holds "
                                   "out whole takes); got {}",
                                   side, given));
}

}  // namespace

Discrimination discriminate(const std::vector<const Motion*>& generated, const std::vector<const Motion*>& real,
                            const DiscriminateOptions& o) {
  if (real.empty() || generated.empty()) throw_bad_argument("the classifier test needs generated and real takes");
  const Motion& like = *real.front();
  for (const Motion* t : real) require_same_points(*t, like.points, like.names, "a reference take", "the first reference");
  for (const Motion* t : generated) require_same_points(*t, like.points, like.names, "a generated take", "the reference");
  const auto gen = take_windows(generated, o), ref = take_windows(real, o);
  require_folds(gen, generated.size(), "generated");
  require_folds(ref, real.size(), "real");
  Discrimination d;
  for (const auto& t : gen) d.generated_windows += int(t.size());
  for (const auto& t : ref) d.real_windows += int(t.size());
  std::vector<double> kind_drop, point_drop;
  d.accuracy = two_fold(gen, ref, like.points, o, &kind_drop, &point_drop);
  const char* kinds[4] = {"pose", "pose spread", "speed", "acceleration"};
  for (int k = 0; k < 4; ++k) d.kinds.push_back({kinds[k], kind_drop[k]});
  for (int p = 0; p < like.points; ++p) d.points.push_back({like.names[p], point_drop[p]});
  auto by_drop = [](const FeatureImportance& x, const FeatureImportance& y) { return x.drop > y.drop; };
  std::stable_sort(d.kinds.begin(), d.kinds.end(), by_drop);
  std::stable_sort(d.points.begin(), d.points.end(), by_drop);
  if (d.points.size() > 5) d.points.resize(5);
  // The floor: the real takes dealt into two sides, each side split into folds again.
  if (ref.size() >= 4) {
    std::vector<std::vector<std::vector<float>>> a, b;
    for (size_t k = 0; k < ref.size(); ++k) (k % 2 ? b : a).push_back(ref[k]);
    d.real_vs_real = two_fold(a, b, like.points, o, nullptr, nullptr);
  }
  return d;
}

}  // namespace choreo

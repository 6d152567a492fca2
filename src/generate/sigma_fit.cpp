#include "generate/sigma_fit.h"

#include <fmt/format.h>

#include <cmath>
#include <optional>
#include <utility>

#include "generate/rnn_generate.h"
#include "motion/error.h"

namespace choreo {

namespace {

// The mean size of a point's `order`-th difference over consecutive frames of each take.
double mean_frame_difference(const float* frames, const std::vector<int>& frames_per_take,
                             int dims, int order) {
  static const double kBinomial[4][4] = {{1, 0, 0, 0}, {1, -1, 0, 0}, {1, -2, 1, 0}, {1, -3, 3, -1}};
  double sum = 0;
  long long n = 0;
  long long row = 0;
  for (int frames_in_take : frames_per_take) {
    for (int t = order; t < frames_in_take; ++t) {
      const float* newest = frames + (row + t) * dims;
      for (int p = 0; p + 2 < dims; p += 3) {
        double d[3] = {0, 0, 0};
        for (int i = 0; i <= order; ++i)
          for (int k = 0; k < 3; ++k) d[k] += kBinomial[order][i] * newest[p + k - i * dims];
        sum += std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        ++n;
      }
    }
    row += frames_in_take;
  }
  return n ? sum / double(n) : 0.0;
}

}  // namespace

double mean_frame_step(const float* frames, const std::vector<int>& frames_per_take, int dims) {
  return mean_frame_difference(frames, frames_per_take, dims, 1);
}

double mean_frame_jerk(const float* frames, const std::vector<int>& frames_per_take, int dims) {
  return mean_frame_difference(frames, frames_per_take, dims, 3);
}

namespace {

struct Pace {
  double speed = 0, jerk = 0;  // over the dancer's (jerk 0 when dancer_jerk is 0)
};

// The mean frame step and jerk of `count` unprompted takes at σ scale s, canonical, over the
// dancer's.
Pace pace_at(const Model& model, float s, double dancer_step, double dancer_jerk,
             const SigmaFitOptions& o) {
  const double fps = model.like().fps > 0 ? model.like().fps : 30.0;
  const int settle = int(std::lround(o.settle_seconds * fps));
  RnnGenerateOptions g;
  g.frames = int(std::lround(o.seconds * fps));
  g.count = o.count;
  g.seed = 0;
  g.sigma_scale = s;
  g.noise_seconds = o.noise_seconds;
  const RnnGenerated made = generate_rnn(model, nullptr, 0, g);
  Pace pace;
  // Measured as the dancer's step is, canonical: centred (a travelling take's travel left out;
  // a take that holds its place loses nothing) and scaled.
  for (const Motion& m : made.takes) {
    const Prepared p = apply_pipeline(model.pipeline(), m.slice(settle, m.frames));
    pace.speed += mean_frame_step(p.data.data(), {p.frames}, p.dims);
    if (dancer_jerk > 0) pace.jerk += mean_frame_jerk(p.data.data(), {p.frames}, p.dims);
  }
  const double takes = double(made.takes.size());
  pace.speed /= takes * dancer_step;
  if (dancer_jerk > 0) pace.jerk /= takes * dancer_jerk;
  return pace;
}

void check_fit(const Model& model, double dancer_step, const SigmaFitOptions& o) {
  if (model.family() != Family::Rnn)
    throw_bad_argument(fmt::format("the σ scale is fitted for rnn models, this is a {} model",
                                   to_string(model.family())));
  if (!(dancer_step > 0))
    throw_bad_argument(fmt::format("fitting the σ scale needs the dancer moving, got a mean step of {}",
                                   dancer_step));
  const double fps = model.like().fps > 0 ? model.like().fps : 30.0;
  if (!(o.settle_seconds >= 0) || (o.seconds - o.settle_seconds) * fps < 4 || o.count < 1 ||
      o.rounds < 1 || !(o.low > 0 && o.low < o.high) || !(o.noise_seconds >= 0))
    throw_bad_argument("fitting the σ scale: bad options");
}

// fit_sigma_scale, measuring the jerk too where dancer_jerk > 0.
SigmaFit fit_at(const Model& model, double dancer_step, double dancer_jerk, const SigmaFitOptions& o) {
  check_fit(model, dancer_step, o);
  // Bisection over log s: faster noise moves the figure faster, so the speed rises with s.
  double lo = std::log(o.low), hi = std::log(o.high);
  Pace at = pace_at(model, o.high, dancer_step, dancer_jerk, o);
  SigmaFit best{o.high, at.speed, o.noise_seconds, at.jerk};
  if (best.speed_ratio <= o.target) return best;  // even the largest scale moves too little
  for (int round = 0; round < o.rounds; ++round) {
    const float s = float(std::exp(0.5 * (lo + hi)));
    at = pace_at(model, s, dancer_step, dancer_jerk, o);
    if (std::abs(at.speed - o.target) < std::abs(best.speed_ratio - o.target))
      best = {s, at.speed, o.noise_seconds, at.jerk};
    (at.speed < o.target ? lo : hi) = std::log(double(s));
  }
  return best;
}

}  // namespace

SigmaFit fit_sigma_scale(const Model& model, double dancer_step, const SigmaFitOptions& o) {
  return fit_at(model, dancer_step, 0.0, o);
}

SigmaFit fit_sampling(const Model& model, double dancer_step, double dancer_jerk,
                      const SigmaFitOptions& options) {
  check_fit(model, dancer_step, options);
  if (!(dancer_jerk > 0))
    throw_bad_argument(fmt::format("fitting the noise time needs the dancer's jerk, got {}", dancer_jerk));
  if (options.noise_times.empty()) throw_bad_argument("fitting the noise time: no time to try");
  const auto off = [](double ratio) { return ratio > 0 ? std::abs(std::log(ratio)) : HUGE_VAL; };
  // Lower is better: first whether the speed is reached (within 10 %), so that a time at which
  // no σ scale in range reaches it (long noise moves little) does not compete on jerk; then how
  // far the jerk is off, or the speed where it is not reached.
  const auto score = [&](const SigmaFit& f) {
    const double speed_off = off(f.speed_ratio / options.target);
    return speed_off < 0.1 ? std::pair{0, off(f.jerk_ratio)} : std::pair{1, speed_off};
  };
  // Every time is tried, not a bisection: the jerk need not fall with the noise time at the
  // scale fitted for each.
  std::optional<SigmaFit> best;
  for (float seconds : options.noise_times) {
    SigmaFitOptions o = options;
    o.noise_seconds = seconds;
    const SigmaFit fit = fit_at(model, dancer_step, dancer_jerk, o);
    if (!best || score(fit) < score(*best)) best = fit;
  }
  return *best;
}

}  // namespace choreo

#include "generate/sigma_fit.h"

#include <fmt/format.h>

#include <cmath>

#include "generate/rnn_generate.h"
#include "motion/error.h"

namespace choreo {

double mean_frame_step(const float* frames, const std::vector<int>& frames_per_take, int dims) {
  double sum = 0;
  long long n = 0;
  const int points = dims / 3;
  long long row = 0;
  for (int frames_in_take : frames_per_take) {
    for (int t = 1; t < frames_in_take; ++t) {
      const float* a = frames + (row + t - 1) * dims;
      const float* b = a + dims;
      for (int p = 0; p < points; ++p) {
        const double dx = b[3 * p] - a[3 * p], dy = b[3 * p + 1] - a[3 * p + 1],
                     dz = b[3 * p + 2] - a[3 * p + 2];
        sum += std::sqrt(dx * dx + dy * dy + dz * dz);
      }
      n += points;
    }
    row += frames_in_take;
  }
  return n ? sum / double(n) : 0.0;
}

namespace {

// The mean frame step of `count` unprompted takes at σ scale s, canonical, over the dancer's.
double speed_ratio_at(const Model& model, float s, double dancer_step, const SigmaFitOptions& o) {
  RnnGenerateOptions g;
  g.frames = o.frames;
  g.count = o.count;
  g.seed = 0;
  g.sigma_scale = s;
  const RnnGenerated made = generate_rnn(model, nullptr, 0, g);
  double sum = 0;
  // Measured as the dancer's step is, canonical: centred (a travelling take's travel left out;
  // a take that holds its place loses nothing) and scaled.
  for (const Motion& m : made.takes) {
    const Prepared p = apply_pipeline(model.pipeline(), m.slice(o.settle, m.frames));
    sum += mean_frame_step(p.data.data(), {p.frames}, p.dims);
  }
  return sum / double(made.takes.size()) / dancer_step;
}

}  // namespace

SigmaFit fit_sigma_scale(const Model& model, double dancer_step, const SigmaFitOptions& o) {
  if (model.family() != Family::Rnn)
    throw_bad_argument(fmt::format("the σ scale is fitted for rnn models, this is a {} model",
                                   to_string(model.family())));
  if (!(dancer_step > 0))
    throw_bad_argument(fmt::format("fitting the σ scale needs the dancer moving, got a mean step of {}",
                                   dancer_step));
  if (o.frames <= o.settle + 1 || o.count < 1 || o.rounds < 1 || !(o.low > 0 && o.low < o.high))
    throw_bad_argument("fitting the σ scale: bad options");
  // Bisection over log s: faster noise moves the figure faster, so the speed rises with s.
  double lo = std::log(o.low), hi = std::log(o.high);
  SigmaFit best{o.high, speed_ratio_at(model, o.high, dancer_step, o)};
  if (best.speed_ratio <= o.target) return best;  // even the largest scale moves too little
  for (int round = 0; round < o.rounds; ++round) {
    const float s = float(std::exp(0.5 * (lo + hi)));
    const double r = speed_ratio_at(model, s, dancer_step, o);
    if (std::abs(r - o.target) < std::abs(best.speed_ratio - o.target)) best = {s, r};
    (r < o.target ? lo : hi) = std::log(double(s));
  }
  return best;
}

}  // namespace choreo

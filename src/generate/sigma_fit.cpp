#include "generate/sigma_fit.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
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

using Clock = std::chrono::steady_clock;

// The log of how far a speed is off the target: the search's function of log σ scale.
double off_target(double speed_ratio, double target) {
  // A figure that stands still is far below any target, not undefined.
  return std::log(std::max(speed_ratio, 1e-12) / target);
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
      o.rounds < 1 || !(o.low > 0 && o.low < o.high) || !(o.noise_seconds >= 0) ||
      !(o.tolerance > 0) || !(o.max_seconds >= 0))
    throw_bad_argument("fitting the σ scale: bad options");
}

// One fit's trials: the rollouts, their clock, the budget and the stop.
class Trials {
 public:
  Trials(const Model& model, double dancer_step, double dancer_jerk, const SigmaFitOptions& o)
      : model_(model), step_(dancer_step), jerk_(dancer_jerk), o_(o), t0_(Clock::now()) {
    const double fps = model.like().fps > 0 ? model.like().fps : 30.0;
    frames_ = int(std::lround(o.seconds * fps));
    settle_ = int(std::lround(o.settle_seconds * fps));
    // Without trials to go by, the first one's time is foreseen from a short rollout (about
    // 1/30 of its frames: each frame costs the same).
    if (o.max_seconds > 0) {
      RnnGenerateOptions g = generation(kDefaultSigmaScale, o.noise_seconds);
      g.frames = std::max(8, frames_ / 30);
      const auto t = Clock::now();
      interrupted_ = generate_rnn(model, nullptr, 0, g).interrupted;
      foreseen_ = seconds_since(t) * double(frames_) / g.frames;
    }
  }

  // Whether one more trial is expected to end within the budget (and nothing stopped the fit).
  bool affordable() {
    if (o_.stop && o_.stop->load()) interrupted_ = true;
    if (interrupted_) return false;
    if (o_.max_seconds <= 0) return true;
    if (seconds() + trial_seconds() <= o_.max_seconds) return true;
    out_of_time_ = true;
    return false;
  }

  // The mean frame step and jerk of `count` unprompted takes at σ scale s, canonical, over the
  // dancer's (the jerk 0 when no dancer's jerk was given). False when stopped.
  bool pace_at(float s, float noise_seconds, double* speed, double* jerk) {
    const auto t = Clock::now();
    const RnnGenerated made = generate_rnn(model_, nullptr, 0, generation(s, noise_seconds));
    if (made.interrupted) {
      interrupted_ = true;
      return false;
    }
    *speed = *jerk = 0;
    // Measured as the dancer's step is, canonical: centred (a travelling take's travel left out;
    // a take that holds its place loses nothing) and scaled.
    for (const Motion& m : made.takes) {
      const Prepared p = apply_pipeline(model_.pipeline(), m.slice(settle_, m.frames));
      *speed += mean_frame_step(p.data.data(), {p.frames}, p.dims);
      if (jerk_ > 0) *jerk += mean_frame_jerk(p.data.data(), {p.frames}, p.dims);
    }
    const double takes = double(made.takes.size());
    *speed /= takes * step_;
    if (jerk_ > 0) *jerk /= takes * jerk_;
    trial_seconds_ += seconds_since(t);
    ++made_;
    return true;
  }

  bool interrupted() const { return interrupted_; }
  bool out_of_time() const { return out_of_time_; }
  int made() const { return made_; }
  // The mean time of a trial made, or before any the one foreseen.
  double trial_seconds() const { return made_ ? trial_seconds_ / made_ : foreseen_; }
  double seconds() const { return seconds_since(t0_); }

 private:
  static double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  }
  RnnGenerateOptions generation(float s, float noise_seconds) const {
    RnnGenerateOptions g;
    g.frames = frames_;
    g.count = o_.count;
    g.seed = 0;
    g.sigma_scale = s;
    g.noise_seconds = noise_seconds;
    g.stop = o_.stop;
    return g;
  }

  const Model& model_;
  double step_, jerk_;
  const SigmaFitOptions& o_;
  Clock::time_point t0_;
  int frames_ = 0, settle_ = 0;
  double foreseen_ = 0, trial_seconds_ = 0;
  int made_ = 0;
  bool interrupted_ = false, out_of_time_ = false;
};

struct Search {
  bool found = false;  // at least one trial made
  SigmaFit fit;        // the trial nearest the target speed
  double slope = 1.0;  // d log speed / d log σ scale, as the trials measured it
};

// The σ scale at which the takes move at the target speed, at one noise time. The speed rises
// with the scale (faster noise moves the figure faster), about as a power of it: a secant search
// over log σ against log speed, from `start`, that keeps to the bracket once the trials have
// been on both sides of the target. It ends within the tolerance, after 1 + rounds trials, at
// the end of the range when the target lies beyond it, or when the trials run out of time.
Search search_scale(Trials& trials, float noise_seconds, float start, double slope,
                    const SigmaFitOptions& o) {
  const double lowest = std::log(double(o.low)), highest = std::log(double(o.high));
  double x = std::clamp(std::log(double(start)), lowest, highest);
  Search out;
  out.slope = slope;
  double below = lowest, above = highest, f_below = 0, f_above = 0;
  bool have_below = false, have_above = false, have_last = false;
  double last_x = 0, last_f = 0;
  for (int trial = 0; trial <= o.rounds && trials.affordable(); ++trial) {
    const float s = float(std::exp(x));
    double speed = 0, jerk = 0;
    if (!trials.pace_at(s, noise_seconds, &speed, &jerk)) break;
    const double f = off_target(speed, o.target);
    if (!out.found || std::abs(f) < std::abs(off_target(out.fit.speed_ratio, o.target)))
      out.fit = {s, speed, noise_seconds, jerk};
    out.found = true;
    if (std::abs(f) < std::log1p(o.tolerance)) break;
    if (f < 0 && (!have_below || x > below)) below = x, f_below = f, have_below = true;
    if (f > 0 && (!have_above || x < above)) above = x, f_above = f, have_above = true;
    // The slope from the last two trials, kept to a sane range: a rollout's speed is noisy.
    if (have_last && std::abs(x - last_x) > 1e-6)
      out.slope = std::clamp((f - last_f) / (x - last_x), 0.25, 4.0);
    double next = x - f / out.slope;
    if (have_below && have_above) {  // inside the bracket, away from its ends
      const double span = above - below;
      next = std::clamp(below - f_below * span / (f_above - f_below), below + 0.1 * span,
                        above - 0.1 * span);
    }
    next = std::clamp(next, lowest, highest);
    if (std::abs(next - x) < 1e-6) break;  // the range's end, and the target beyond it
    have_last = true;
    last_x = x, last_f = f;
    x = next;
  }
  return out;
}

SigmaFit ended(SigmaFit fit, const Trials& trials, int times_tried) {
  if (trials.interrupted()) fit.status = FitStatus::Interrupted;
  fit.trials = trials.made();
  fit.noise_times_tried = times_tried;
  fit.trial_seconds = trials.trial_seconds();
  fit.seconds = trials.seconds();
  return fit;
}

}  // namespace

SigmaFit fit_sigma_scale(const Model& model, double dancer_step, const SigmaFitOptions& o) {
  check_fit(model, dancer_step, o);
  Trials trials(model, dancer_step, 0.0, o);
  const Search s = search_scale(trials, o.noise_seconds, kDefaultSigmaScale, 1.0, o);
  SigmaFit fit = s.fit;
  if (!s.found) fit.status = FitStatus::OutOfTime;
  return ended(fit, trials, s.found ? 1 : 0);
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
  // scale fitted for each. Those nearest the default first, so that a budget that affords a few
  // tries the likeliest; each starts from the scale fitted at the nearest time tried.
  const auto apart = [](float a, float b) { return std::abs(std::log(double(a) / double(b))); };
  std::vector<float> order = options.noise_times;
  std::stable_sort(order.begin(), order.end(), [&](float a, float b) {
    return apart(a, kDefaultNoiseSeconds) < apart(b, kDefaultNoiseSeconds);
  });
  Trials trials(model, dancer_step, dancer_jerk, options);
  std::vector<Search> fitted;
  std::optional<SigmaFit> best;
  for (float seconds : order) {
    float start = kDefaultSigmaScale;
    double slope = 1.0, nearest = HUGE_VAL;
    for (const Search& s : fitted)
      if (apart(seconds, s.fit.noise_seconds) < nearest)
        nearest = apart(seconds, s.fit.noise_seconds), start = s.fit.sigma_scale, slope = s.slope;
    const Search s = search_scale(trials, seconds, start, slope, options);
    if (!s.found || trials.interrupted()) break;
    fitted.push_back(s);
    if (!best || score(s.fit) < score(*best)) best = s.fit;
    if (trials.out_of_time()) break;
  }
  SigmaFit fit;
  if (best) fit = *best;
  else fit.status = FitStatus::OutOfTime;
  return ended(fit, trials, int(fitted.size()));
}

}  // namespace choreo

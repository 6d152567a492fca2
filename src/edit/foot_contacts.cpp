// Foot contacts from height and speed, with hysteresis and minimum lengths.
#include "edit/foot_contacts.h"

#include <algorithm>
#include <cmath>

#include "motion/error.h"
#include "preprocess/axes.h"

namespace choreo {

namespace {

double distance(const float* a, const float* b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// Speed of point p at frame f in units per second: central differences inside the take, one
// side at its ends; -1 where a sample it needs is missing.
double point_speed(const Motion& m, int f, int p) {
  const int a = std::max(0, f - 1), b = std::min(m.frames - 1, f + 1);
  if (b == a || !m.is_valid(a, p) || !m.is_valid(b, p)) return -1.0;
  return distance(m.at(b, p), m.at(a, p)) * m.fps / double(b - a);
}

double mean_leg_length(const Motion& m, const LegChain& leg) {
  double sum = 0;
  int n = 0;
  for (int f = 0; f < m.frames; ++f) {
    if (!m.is_valid(f, leg.hip) || !m.is_valid(f, leg.knee) || !m.is_valid(f, leg.ankle)) continue;
    sum += distance(m.at(f, leg.hip), m.at(f, leg.knee)) + distance(m.at(f, leg.knee), m.at(f, leg.ankle));
    ++n;
  }
  return n ? sum / n : 0.0;
}

void check(const FootContactOptions& o) {
  auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v))
      throw_bad_argument(std::string("foot contacts: ") + name + " must be a positive number");
  };
  positive(o.height_fraction, "height_fraction");
  positive(o.speed_fraction, "speed_fraction");
  if (!(o.release_factor >= 1) || !std::isfinite(o.release_factor))
    throw_bad_argument("foot contacts: release_factor must be at least 1");
  if (!(o.min_contact_seconds >= 0) || !(o.min_gap_seconds >= 0))
    throw_bad_argument("foot contacts: min_contact_seconds and min_gap_seconds must be >= 0");
}

// Runs of true in `on` as [begin, end), with gaps shorter than min_gap closed and runs shorter
// than min_length then dropped.
std::vector<FootContact> runs_of(const std::vector<char>& on, int min_gap, int min_length) {
  std::vector<FootContact> runs;
  for (int f = 0; f < int(on.size());) {
    if (!on[size_t(f)]) {
      ++f;
      continue;
    }
    int e = f;
    while (e < int(on.size()) && on[size_t(e)]) ++e;
    if (!runs.empty() && f - runs.back().end < min_gap)
      runs.back().end = e;
    else
      runs.push_back({f, e});
    f = e;
  }
  std::vector<FootContact> kept;
  for (const FootContact& r : runs)
    if (r.end - r.begin >= min_length) kept.push_back(r);
  return kept;
}

}  // namespace

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

std::vector<LegChain> legs_of(const Motion& take, const std::string& what) {
  std::vector<LegChain> legs = leg_chains(take);
  if (!legs.empty()) return legs;
  const std::string has = take.skeleton
                              ? "its skeleton of " + std::to_string(take.points) +
                                    " joints has no leg named as one (UpperLeg_L, lThigh, LeftUpLeg ...)"
                              : "it has " + std::to_string(take.points) + " points and no skeleton";
  throw_bad_input(what, "no feet found: cleaning feet needs a skeleton with a hip-knee-ankle chain "
                        "for each leg (a BVH take, or one generated from a model trained on BVH); " +
                            has);
}

std::vector<LegContacts> detect_foot_contacts(const Motion& take, const FootContactOptions& options,
                                              const std::string& what) {
  check(options);
  const std::vector<LegChain> chains = legs_of(take, what);
  const int up = up_index(take.up);
  const double fps = take.fps > 0 ? take.fps : 30.0;

  std::vector<LegContacts> legs;
  double leg_length = 0;
  for (const LegChain& c : chains) {
    LegContacts l;
    l.leg = c;
    l.foot = {c.ankle};
    if (c.toe >= 0) l.foot.push_back(c.toe);
    l.leg_length = mean_leg_length(take, c);
    leg_length += l.leg_length / double(chains.size());
    legs.push_back(l);
  }
  // One scale for both legs, so that a dancer's two feet are judged alike.
  const double height_limit = options.height_fraction * leg_length;

  // Each kind of foot point (ankle, toe) has its own ground: an ankle stands higher than a toe.
  double ground[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    std::vector<double> heights;
    for (const LegContacts& l : legs)
      if (k < int(l.foot.size()))
        for (int f = 0; f < take.frames; ++f)
          if (take.is_valid(f, l.foot[size_t(k)])) heights.push_back(take.at(f, l.foot[size_t(k)])[up]);
    ground[k] = quantile(heights, 0.05);
  }

  // A take whose feet glide while down (a generator's) is judged by its own glide: the limit is
  // at least the median speed of its low foot points.
  std::vector<double> low_speeds;
  for (const LegContacts& l : legs)
    for (int k = 0; k < int(l.foot.size()); ++k)
      for (int f = 0; f < take.frames; ++f) {
        const int p = l.foot[size_t(k)];
        if (!take.is_valid(f, p) || take.at(f, p)[up] - ground[k] > height_limit) continue;
        const double v = point_speed(take, f, p);
        if (v >= 0) low_speeds.push_back(v);
      }
  const double speed_limit = std::max(options.speed_fraction * leg_length,
                                      options.glide_factor * quantile(low_speeds, 0.5));
  const int min_gap = int(std::lround(options.min_gap_seconds * fps));
  const int min_length = std::max(1, int(std::lround(options.min_contact_seconds * fps)));
  for (LegContacts& l : legs) {
    std::vector<char> foot_on(size_t(take.frames), 0);
    for (int k = 0; k < int(l.foot.size()); ++k) {
      const int p = l.foot[size_t(k)];
      std::vector<char> on(size_t(take.frames), 0), planted_at(size_t(take.frames), 0);
      bool in_contact = false;
      for (int f = 0; f < take.frames; ++f) {
        const double v = take.is_valid(f, p) ? point_speed(take, f, p) : -1.0;
        if (v < 0) {
          in_contact = false;
          continue;
        }
        const double h = take.at(f, p)[up] - ground[k];
        const bool planted = h <= height_limit && v <= speed_limit;
        const bool held = h <= options.release_factor * height_limit && v <= options.release_factor * speed_limit;
        in_contact = planted || (in_contact && held);
        on[size_t(f)] = in_contact;
        planted_at[size_t(f)] = planted;
      }
      // Hysteresis bridges a wobble, it does not stretch a contact: each ends on a planted frame
      // (the lock then lets go of a foot that is still slow).
      for (int f = take.frames - 1; f >= 0; --f)
        if (on[size_t(f)] && !planted_at[size_t(f)] && (f + 1 == take.frames || !on[size_t(f + 1)])) on[size_t(f)] = 0;
      l.planted.push_back(runs_of(on, min_gap, min_length));
      for (const FootContact& c : l.planted.back())
        for (int f = c.begin; f < c.end; ++f) foot_on[size_t(f)] = 1;
    }
    l.contacts = runs_of(foot_on, 0, 1);
  }
  return legs;
}

}  // namespace choreo

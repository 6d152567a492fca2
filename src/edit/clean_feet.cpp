// Locks each foot contact in place with two-bone IK on the leg, blended in and out.
#include "edit/clean_feet.h"

#include <algorithm>
#include <cmath>

#include "eval/motion_metrics.h"
#include "motion/error.h"

namespace choreo {

namespace {

struct V3 {
  double x = 0, y = 0, z = 0;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double norm(V3 a) { return std::sqrt(dot(a, a)); }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

V3 get(const Motion& m, int f, int p) {
  const float* x = m.at(f, p);
  return {x[0], x[1], x[2]};
}
void add(Motion& m, int f, int p, V3 d) {
  float* x = m.at(f, p);
  x[0] = float(x[0] + d.x), x[1] = float(x[1] + d.y), x[2] = float(x[2] + d.z);
}

double smoothstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3 - 2 * u);
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

// |x(f+1) - 2 x(f) + x(f-1)| fps² of point p, for 1 <= f <= frames - 2; 0 where a sample is missing.
double acceleration(const Motion& m, int f, int p) {
  if (!m.is_valid(f - 1, p) || !m.is_valid(f, p) || !m.is_valid(f + 1, p)) return 0.0;
  const double fps = m.fps > 0 ? m.fps : 30.0;
  return norm(get(m, f + 1, p) - 2.0 * get(m, f, p) + get(m, f - 1, p)) * fps * fps;
}

bool all_valid(const Motion& m, int f, std::initializer_list<int> points) {
  for (int p : points)
    if (!m.is_valid(f, p)) return false;
  return true;
}

// The points at or below `joint` (parents[i] < i: a joint's descendants come after it).
std::vector<char> subtree(const std::vector<int>& parents, int joint) {
  std::vector<char> in(parents.size(), 0);
  in[size_t(joint)] = 1;
  for (size_t i = size_t(joint) + 1; i < parents.size(); ++i)
    if (parents[i] >= 0 && in[size_t(parents[i])]) in[i] = 1;
  return in;
}

// The ramp (frames) that carries a foot `distance` to or from its lock with a smoothstep whose
// peak acceleration, 6 distance / T², stays within `limit` (T = ramp + 1 frames).
int ramp_frames(double distance, double limit, double fps, int min_frames, int max_frames) {
  if (limit <= 0 || distance <= 0) return min_frames;
  const int frames = int(std::ceil(std::sqrt(6.0 * distance / limit) * fps)) - 1;
  return std::clamp(frames, min_frames, max_frames);
}

// One locked contact of a foot point: frames [begin, end), pulled toward `at` over its first
// ramp_in frames, held there, and let go over its last ramp_out frames.
struct Plant {
  int begin = 0, end = 0;
  V3 at;
  int ramp_in = 0, ramp_out = 0;
};

double median(std::vector<double> v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(mid), v.end());
  return v[mid];
}

struct Ramps {
  double limit = 0;  // units/s²
  double fps = 30;
  int min_frames = 0, max_frames = 0;
  double hold = 0;  // the farthest a lock may be from where the take has the point (units)
};

// [begin, end) cut into stretches over each of which the point stays within a box of diagonal
// 2 * hold, so that no lock is far from where the take has the foot: a long slide or a pivot
// becomes a few plants in a row, not one lock that drags the leg across the floor.
std::vector<FootContact> stretches(const Motion& m, int point, int begin, int end, double hold) {
  std::vector<FootContact> out;
  int from = begin;
  double lo[3], hi[3];
  for (int f = begin; f < end; ++f) {
    if (!m.is_valid(f, point)) continue;
    const float* x = m.at(f, point);
    if (f == from) {
      for (int k = 0; k < 3; ++k) lo[k] = hi[k] = x[k];
      continue;
    }
    double n[3], diagonal = 0;
    for (int k = 0; k < 3; ++k) {
      const double a = std::min(lo[k], double(x[k])), b = std::max(hi[k], double(x[k]));
      n[k] = b - a;
      diagonal += n[k] * n[k];
    }
    if (std::sqrt(diagonal) > 2 * hold) {
      out.push_back({from, f});
      from = f;
      for (int k = 0; k < 3; ++k) lo[k] = hi[k] = x[k];
      continue;
    }
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], double(x[k])), hi[k] = std::max(hi[k], double(x[k]));
  }
  out.push_back({from, end});
  return out;
}

// A foot point's contacts as plants, cut to `spans` (each [begin, end); one span of the whole
// take when there are none). The lock is the point's median position over the contact (where a
// real foot rests, whatever it does as it lands and lifts; the middle of a slide).
std::vector<Plant> plants_of(const Motion& m, int point, const std::vector<FootContact>& contacts,
                             const std::vector<FootContact>& spans, const Ramps& r) {
  std::vector<Plant> out;
  for (const FootContact& span : spans)
    for (const FootContact& c : contacts) {
      if (std::max(c.begin, span.begin) >= std::min(c.end, span.end)) continue;
      for (const FootContact& piece :
           stretches(m, point, std::max(c.begin, span.begin), std::min(c.end, span.end), r.hold)) {
      Plant p;
      p.begin = piece.begin, p.end = piece.end;
      // A contact cut by the span's edge is locked where the unchanged frame beyond it has the
      // foot, with no ramp there; one cut at both edges is left alone (the two frames need not
      // agree).
      const bool cut_in = p.begin == span.begin && span.begin > 0;
      const bool cut_out = p.end == span.end && span.end < m.frames;
      if (cut_in && cut_out) continue;
      if (cut_in || cut_out) {
        const int f = cut_in ? span.begin - 1 : span.end;
        if (!m.is_valid(f, point)) continue;
        p.at = get(m, f, point);
      } else {
        std::vector<double> xs[3];
        for (int f = p.begin; f < p.end; ++f)
          if (m.is_valid(f, point))
            for (int k = 0; k < 3; ++k) xs[k].push_back(m.at(f, point)[k]);
        if (xs[0].empty()) continue;
        p.at = {median(xs[0]), median(xs[1]), median(xs[2])};
      }
      // The other point of the foot may be held up to `hold` away from where the take has it,
      // which this one meets as it is let go: the ramp allows for both.
      const double d_in = (m.is_valid(p.begin, point) ? norm(p.at - get(m, p.begin, point)) : 0.0) + r.hold;
      const double d_out = (m.is_valid(p.end - 1, point) ? norm(p.at - get(m, p.end - 1, point)) : 0.0) + r.hold;
      p.ramp_in = cut_in ? 0 : ramp_frames(d_in, r.limit, r.fps, r.min_frames, r.max_frames);
      p.ramp_out = cut_out ? 0 : ramp_frames(d_out, r.limit, r.fps, r.min_frames, r.max_frames);
      // Both ramps inside the contact: a short one shares its frames out between them.
      const int length = p.end - p.begin, want = p.ramp_in + p.ramp_out;
      if (want > length) {
        p.ramp_in = int(int64_t(length) * p.ramp_in / want);
        p.ramp_out = length - p.ramp_in;
      }
      out.push_back(p);
      }
    }
  return out;
}

// How far a point is pulled toward one of its plants on each frame (0: as the take has it, 1:
// locked) and where that plant is.
struct Pull {
  std::vector<double> weight;
  std::vector<V3> at;
};

Pull pull_of(const std::vector<Plant>& plants, int frames) {
  Pull pull{std::vector<double>(size_t(frames), 0.0), std::vector<V3>(size_t(frames))};
  auto set = [&](int f, double w, const Plant& p) {
    if (f < 0 || f >= frames) return;
    pull.weight[size_t(f)] = w, pull.at[size_t(f)] = p.at;
  };
  for (const Plant& p : plants)
    for (int f = p.begin; f < p.end; ++f) {
      double w = 1.0;
      if (f < p.begin + p.ramp_in) w = smoothstep(double(f - p.begin + 1) / (p.ramp_in + 1));
      if (f >= p.end - p.ramp_out) w = std::min(w, smoothstep(double(p.end - f) / (p.ramp_out + 1)));
      set(f, w, p);
    }
  return pull;
}

// The rotation that turns unit vector a onto unit vector b by the shortest way, applied to v.
V3 turn(V3 a, V3 b, V3 v) {
  const V3 axis = cross(a, b);
  const double c = dot(a, b);
  if (c < -0.999999) return v;  // opposite: no single shortest turn (a foot never flips so)
  // Rodrigues with sin and 1 - cos folded in: v' = v c + (k × v) + k (k · v) / (1 + c).
  return c * v + cross(axis, v) + (dot(axis, v) / (1 + c)) * axis;
}

// Puts the leg's ankle at `ankle_to` and points the foot at `toe_to` (the toe's target; ignored
// without a toe) on frame f by two-bone IK, from `original`'s pose of that frame; false when the
// pose has no solution (a zero-length bone). `bend` is the knee's bend direction, carried from
// frame to frame for a straight leg.
bool place_foot(Motion& take, const Motion& original, int f, const LegChain& c, V3 ankle_to, V3 toe_to,
                bool turn_foot, const std::vector<char>& foot, const std::vector<char>& with_knee, V3& bend,
                int& out_of_reach) {
  const V3 hip = get(original, f, c.hip), knee = get(original, f, c.knee), ankle = get(original, f, c.ankle);
  const double thigh = norm(knee - hip), shin = norm(ankle - knee);
  double reach = norm(ankle_to - hip);
  if (reach < 1e-12 || thigh <= 0 || shin <= 0) return false;
  const V3 u = (1.0 / reach) * (ankle_to - hip);
  const double lo = std::abs(thigh - shin), hi = thigh + shin;
  if (reach > hi * (1 + 1e-9)) ++out_of_reach;
  // Soft reach: a nearly straight leg stretched further would snap its knee (the knee moves as
  // 1 / its distance from the hip-foot line), so beyond 90 % of the leg's length the stretch
  // past the take's own reach is eased toward full extension (the foot falls a little short of
  // its lock instead), and the take's own pose is kept as it is.
  const double own = norm(ankle - hip), base = 0.9 * hi;
  auto soft = [&](double r) { return r <= base ? r : base + (hi - base) * (1 - std::exp(-(r - base) / (hi - base))); };
  if (reach > own) reach = own + soft(reach) - soft(own);
  reach = std::clamp(reach, lo, hi);
  // The knee on the circle of points a thigh from the hip and a shin from the foot, on the side
  // the take bends it to.
  const double along = (thigh * thigh - shin * shin + reach * reach) / (2 * reach);
  const double out = std::sqrt(std::max(0.0, thigh * thigh - along * along));
  V3 side = (knee - hip) - dot(knee - hip, u) * u;
  if (norm(side) < 1e-6 * thigh) side = bend - dot(bend, u) * u;
  if (norm(side) < 1e-6 * thigh) {  // a straight leg with no history: any side will do
    side = cross(u, V3{1, 0, 0});
    if (norm(side) < 1e-3) side = cross(u, V3{0, 1, 0});
  }
  bend = (1.0 / norm(side)) * side;
  const V3 new_ankle = hip + reach * u;
  const V3 knee_move = (hip + along * u + out * bend) - knee;
  // The foot turns about the ankle so that the toe points at its target.
  V3 from, to;
  if (turn_foot && c.toe >= 0) {
    from = get(original, f, c.toe) - ankle, to = toe_to - new_ankle;
    if (norm(from) > 0 && norm(to) > 0) from = (1.0 / norm(from)) * from, to = (1.0 / norm(to)) * to;
    else turn_foot = false;
  } else {
    turn_foot = false;
  }
  for (int p = 0; p < take.points; ++p) {
    if (foot[size_t(p)]) {
      const V3 q = get(original, f, p) - ankle;
      const V3 moved = new_ankle + (turn_foot ? turn(from, to, q) : q);
      float* x = take.at(f, p);
      x[0] = float(moved.x), x[1] = float(moved.y), x[2] = float(moved.z);
    } else if (with_knee[size_t(p)]) {
      add(take, f, p, knee_move);
    }
  }
  return true;
}

}  // namespace

CleanFeetReport clean_feet(Motion& take, const CleanFeetOptions& options, const std::string& what) {
  if (!(options.min_blend_seconds >= 0) || !(options.max_blend_seconds >= options.min_blend_seconds) ||
      !std::isfinite(options.max_blend_seconds))
    throw_bad_argument("clean feet: need 0 <= min_blend_seconds <= max_blend_seconds");
  if (!(options.blend_acceleration > 0) || !std::isfinite(options.blend_acceleration))
    throw_bad_argument("clean feet: blend_acceleration must be a positive number");
  CleanFeetReport report;
  report.legs = detect_foot_contacts(take, options.contacts, what);
  const Motion original = take;
  const double fps = take.fps > 0 ? take.fps : 30.0;
  const std::vector<int>& parents = take.skeleton->parents;

  std::vector<double> accelerations;
  accelerations.reserve(size_t(std::max(0, take.frames - 2)) * size_t(take.points));
  for (int f = 1; f + 1 < take.frames; ++f)
    for (int p = 0; p < take.points; ++p) accelerations.push_back(acceleration(original, f, p));
  report.acceleration_p95 = quantile(accelerations, 0.95);
  const double limit = options.blend_acceleration * report.acceleration_p95;
  const int min_ramp = int(std::lround(options.min_blend_seconds * fps));
  const int max_ramp = std::max(min_ramp, int(std::lround(options.max_blend_seconds * fps)));

  std::vector<FootContact> spans = options.spans;
  for (const FootContact& sp : spans)
    if (sp.begin < 0 || sp.end > take.frames || sp.begin >= sp.end)
      throw_bad_argument("clean feet: span " + std::to_string(sp.begin) + ":" + std::to_string(sp.end) +
                         " is not a range of frames inside " + what + "'s " + std::to_string(take.frames));
  if (spans.empty()) spans.push_back({0, take.frames});
  double leg_length = 0;
  for (const LegContacts& l : report.legs) leg_length = std::max(leg_length, l.leg_length);
  const Ramps ramps{limit, fps, min_ramp, max_ramp, options.hold_fraction * leg_length};

  std::vector<char> changed(size_t(take.frames), 0);
  for (const LegContacts& leg : report.legs) {
    const LegChain& c = leg.leg;
    std::vector<std::vector<Plant>> plants;  // per point of leg.foot
    std::vector<Pull> pulls;
    for (size_t k = 0; k < leg.foot.size(); ++k) {
      plants.push_back(plants_of(original, leg.foot[k], leg.planted[k], spans, ramps));
      pulls.push_back(pull_of(plants.back(), take.frames));
      report.contacts += int(plants.back().size());
    }
    const std::vector<char> foot = subtree(parents, c.ankle);
    std::vector<char> with_knee = subtree(parents, c.knee);  // the knee, and what hangs from it alone
    for (size_t i = 0; i < with_knee.size(); ++i)
      if (foot[i]) with_knee[i] = 0;

    V3 bend;
    const bool has_toe = leg.foot.size() > 1;
    for (int f = 0; f < take.frames; ++f) {
      const double wa = pulls[0].weight[size_t(f)], wt = has_toe ? pulls[1].weight[size_t(f)] : 0.0;
      if (wa <= 0 && wt <= 0) continue;
      if (!all_valid(original, f, {c.hip, c.knee, c.ankle}) || (has_toe && !original.is_valid(f, c.toe))) continue;
      const V3 ankle = get(original, f, c.ankle);
      const V3 toe = has_toe ? get(original, f, c.toe) : ankle;
      // Each point toward its own lock, and as far as it is not locked, along with the other's.
      const V3 own_a = wa > 0 ? wa * (pulls[0].at[size_t(f)] - ankle) : V3{};
      const V3 own_t = wt > 0 ? wt * (pulls.back().at[size_t(f)] - toe) : V3{};
      const V3 ankle_to = ankle + own_a + (1 - wa) * own_t;
      const V3 toe_to = toe + own_t + (1 - wt) * own_a;
      if (place_foot(take, original, f, c, ankle_to, toe_to, has_toe, foot, with_knee, bend, report.out_of_reach))
        changed[size_t(f)] = 1;
    }

    // The pop check's frames: each ramp and two frames either side of it.
    std::vector<char> edge(size_t(take.frames), 0);
    for (const std::vector<Plant>& point_plants : plants)
      for (const Plant& p : point_plants) {
        for (int f = p.begin - 2; f <= p.begin + p.ramp_in + 1; ++f)
          if (f >= 0 && f < take.frames) edge[size_t(f)] = 1;
        for (int f = p.end - p.ramp_out - 2; f <= p.end + 1; ++f)
          if (f >= 0 && f < take.frames) edge[size_t(f)] = 1;
      }
    for (int f = 1; f + 1 < take.frames; ++f) {
      if (!edge[size_t(f)]) continue;
      for (int p = 0; p < take.points; ++p) {
        if (!foot[size_t(p)] && !with_knee[size_t(p)]) continue;
        const double after = acceleration(take, f, p), before = acceleration(original, f, p);
        report.edge_acceleration = std::max(report.edge_acceleration, after);
        report.edge_acceleration_before = std::max(report.edge_acceleration_before, before);
        report.edge_acceleration_added = std::max(report.edge_acceleration_added, after - before);
      }
    }
  }
  report.frames_changed = int(std::count(changed.begin(), changed.end(), 1));
  report.skating_before = foot_skating(original);
  report.skating_after = foot_skating(take);
  return report;
}

}  // namespace choreo

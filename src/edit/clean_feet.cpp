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

// One locked contact of a foot point: frames [begin, end) at `at`, reached over ramp_in frames
// before and left over ramp_out frames after (in the air, where the foot moves anyway: a ramp
// inside the contact would only gather its slide into fewer, faster frames). A contact cut by a
// span's edge has no ramp there.
struct Plant {
  int begin = 0, end = 0;
  V3 at;
  int ramp_in = 0, ramp_out = 0;
  bool cut_in = false, cut_out = false;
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
};

// The ramp (frames) over which a cubic Hermite carries a foot from `offset` off where the take
// has it, moving at `speed` relative to it (units/s), to no offset and no relative speed, with
// its peak acceleration, 6 offset / T² + 4 speed / T, within the limit (T = ramp frames / fps).
int ramp_frames(double offset, double speed, const Ramps& r) {
  if (r.limit <= 0) return r.min_frames;
  const double seconds = (4 * speed + std::sqrt(16 * speed * speed + 24 * r.limit * offset)) / (2 * r.limit);
  return std::clamp(int(std::ceil(seconds * r.fps)), r.min_frames, r.max_frames);
}

// The ramps a plant's edges need: the lock's offset there and the take's own speed it stops.
int ramp_in_needed(const Motion& m, int point, const Plant& p, const Ramps& r) {
  const double v = norm(get(m, p.begin, point) - get(m, std::max(0, p.begin - 1), point)) * r.fps;
  return ramp_frames(norm(p.at - get(m, p.begin, point)), v, r);
}
int ramp_out_needed(const Motion& m, int point, const Plant& p, const Ramps& r) {
  const double v = norm(get(m, std::min(m.frames - 1, p.end), point) - get(m, p.end - 1, point)) * r.fps;
  return ramp_frames(norm(p.at - get(m, p.end - 1, point)), v, r);
}

// A foot point's contacts as plants, cut to `spans` (each [begin, end); one span of the whole
// take when there are none). The lock is the point's median position over the contact: where a
// real foot rests, whatever it does as it lands and lifts; the middle of a slide. Each ramp is as
// long as its edge needs; where two ramps (or a ramp and a span's edge) do not fit between their
// contacts, the contacts give up frames at that edge (the foot is let go sooner, nearer its
// lock, so that it needs less) until they do, and share what there is once a contact is down to
// one frame.
std::vector<Plant> plants_of(const Motion& m, int point, const std::vector<FootContact>& contacts,
                             const std::vector<FootContact>& spans, const Ramps& r) {
  std::vector<Plant> out;
  for (const FootContact& span : spans) {
    std::vector<Plant> in_span;
    for (const FootContact& c : contacts) {
      Plant p;
      p.begin = std::max(c.begin, span.begin), p.end = std::min(c.end, span.end);
      if (p.begin >= p.end) continue;
      // A contact cut by the span's edge is locked where the unchanged frame beyond it has the
      // foot; one cut at both edges is left alone (the two frames need not agree).
      p.cut_in = p.begin == span.begin && span.begin > 0;
      p.cut_out = p.end == span.end && span.end < m.frames;
      if (p.cut_in && p.cut_out) continue;
      if (p.cut_in || p.cut_out) {
        const int f = p.cut_in ? span.begin - 1 : span.end;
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
      in_span.push_back(p);
    }
    auto needs = [&](Plant& p) {
      p.ramp_in = p.cut_in ? 0 : ramp_in_needed(m, point, p, r);
      p.ramp_out = p.cut_out ? 0 : ramp_out_needed(m, point, p, r);
    };
    for (Plant& p : in_span) needs(p);
    // Between each pair of neighbours, and between a span's edge inside the take and its first
    // or last contact.
    for (size_t k = 0; k <= in_span.size(); ++k) {
      Plant* left = k > 0 ? &in_span[k - 1] : nullptr;
      Plant* right = k < in_span.size() ? &in_span[k] : nullptr;
      if ((!left && span.begin == 0) || (!right && span.end == m.frames) || (!left && !right)) continue;
      for (;;) {
        const int from = left ? left->end : span.begin, to = right ? right->begin : span.end;
        const int want = (left ? left->ramp_out : 0) + (right ? right->ramp_in : 0);
        if (want <= to - from) break;
        const bool left_gives = left && left->end - left->begin > 1 &&
                                (!right || right->end - right->begin <= 1 || left->ramp_out >= right->ramp_in);
        const bool right_gives = !left_gives && right && right->end - right->begin > 1;
        if (left_gives) --left->end, needs(*left);
        else if (right_gives) ++right->begin, needs(*right);
        if (!left_gives && !right_gives) {  // share what there is
          const int gap = to - from;
          if (left && right) {
            left->ramp_out = int(int64_t(gap) * left->ramp_out / std::max(1, want));
            right->ramp_in = gap - left->ramp_out;
          } else if (left) {
            left->ramp_out = gap;
          } else {
            right->ramp_in = gap;
          }
          break;
        }
      }
    }
    out.insert(out.end(), in_span.begin(), in_span.end());
  }
  return out;
}

// A point's correction on every frame (what is added to where the take has it) and how much it
// is held (1 over a contact, falling to 0 over its ramps; how far the other point of the foot
// goes along with it). Over a contact the correction puts the point at its lock; over a ramp a
// cubic Hermite takes it from the lock's offset and the stopped velocity at the contact's edge
// to nothing: position and velocity are continuous everywhere.
struct Pull {
  std::vector<double> weight;
  std::vector<V3> correction;
};

Pull pull_of(const Motion& m, int point, const std::vector<Plant>& plants) {
  Pull pull{std::vector<double>(size_t(m.frames), 0.0), std::vector<V3>(size_t(m.frames))};
  auto set = [&](int f, double w, V3 c) {
    if (f < 0 || f >= m.frames) return;
    pull.weight[size_t(f)] = w, pull.correction[size_t(f)] = c;
  };
  for (const Plant& p : plants) {
    for (int f = p.begin; f < p.end; ++f) set(f, 1.0, p.at - get(m, f, point));
    if (p.ramp_in > 0) {
      // Ending at frame b with the lock's offset and the slope that cancels the take's step into b.
      const int b = p.begin, r = p.ramp_in;
      const V3 c = p.at - get(m, b, point);
      const V3 slope = b > 0 ? get(m, b - 1, point) - get(m, b, point) : V3{};  // per frame
      for (int f = b - r; f < b; ++f) {
        const double u = double(f - (b - r)) / r;
        const double h01 = u * u * (3 - 2 * u), h11 = u * u * (u - 1);
        set(f, smoothstep(u), h01 * c + (h11 * r) * slope);
      }
    }
    if (p.ramp_out > 0) {
      const int e = p.end - 1, r = p.ramp_out;
      const V3 c = p.at - get(m, e, point);
      const V3 slope = e + 1 < m.frames ? get(m, e, point) - get(m, e + 1, point) : V3{};
      for (int f = e + 1; f <= e + r; ++f) {
        const double u = double(f - e) / r;
        const double h00 = 1 - u * u * (3 - 2 * u), h10 = u * (1 - u) * (1 - u);
        set(f, 1 - smoothstep(u), h00 * c + (h10 * r) * slope);
      }
    }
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

// How far each frame's leg may change its reach, 0 (held straight: its reach stays) to 1 (bent):
// the knee would jump 6 cm to take 1 cm off a straight 80 cm leg, so a leg whose knee is within a
// fifth of the shorter bone of its hip-foot line moves its foot about the hip instead.
std::vector<double> bent_of(const Motion& m, const LegChain& c) {
  std::vector<double> raw(size_t(m.frames), 1.0);
  for (int f = 0; f < m.frames; ++f) {
    if (!all_valid(m, f, {c.hip, c.knee, c.ankle})) continue;
    const V3 hip = get(m, f, c.hip), knee = get(m, f, c.knee), ankle = get(m, f, c.ankle);
    const double own = norm(ankle - hip), shorter = std::min(norm(knee - hip), norm(ankle - knee));
    if (own <= 0 || shorter <= 0) continue;
    const V3 u = (1.0 / own) * (ankle - hip);
    raw[size_t(f)] = std::min(1.0, norm((knee - hip) - dot(knee - hip, u) * u) / (0.2 * shorter));
  }
  // The least over 0.1 s either side, then its mean over the same: never above a frame's own,
  // and free of the frame-to-frame wander of a capture's nearly straight knee.
  const int half = std::max(1, int(std::lround(0.2 * (m.fps > 0 ? m.fps : 30.0))));
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<double> next(raw.size());
    for (int f = 0; f < m.frames; ++f) {
      double least = 1.0, sum = 0;
      int n = 0;
      for (int g = std::max(0, f - half); g <= std::min(m.frames - 1, f + half); ++g)
        least = std::min(least, raw[size_t(g)]), sum += raw[size_t(g)], ++n;
      next[size_t(f)] = pass == 0 ? least : sum / n;
    }
    raw.swap(next);
  }
  return raw;
}

// Puts the leg's ankle at `ankle_to` and points the foot at `toe_to` (the toe's target; ignored
// without a toe) on frame f by two-bone IK, from `original`'s pose of that frame; false when the
// pose has no solution (a zero-length bone). `bend` is the knee's bend direction, carried from
// frame to frame for a straight leg (the normal of its plane).
bool place_foot(Motion& take, const Motion& original, int f, const LegChain& c, V3 ankle_to, V3 toe_to,
                double bent, bool turn_foot, const std::vector<char>& foot, const std::vector<char>& with_knee, V3& bend,
                int& out_of_reach) {
  const V3 hip = get(original, f, c.hip), knee = get(original, f, c.knee), ankle = get(original, f, c.ankle);
  const double thigh = norm(knee - hip), shin = norm(ankle - knee);
  double reach = norm(ankle_to - hip);
  if (reach < 1e-12 || thigh <= 0 || shin <= 0) return false;
  const V3 u = (1.0 / reach) * (ankle_to - hip);
  const double lo = std::abs(thigh - shin), hi = thigh + shin;
  if (reach > hi * (1 + 1e-9)) ++out_of_reach;
  // Soft reach: a nearly straight leg stretched further would snap its knee (the knee moves as
  // 1 / its distance from the hip-foot line), so beyond 95 % of the leg's length the stretch
  // past the take's own reach is eased toward full extension (the foot falls a little short of
  // its lock instead), and the take's own pose is kept as it is.
  const double own = norm(ankle - hip), base = 0.95 * hi;
  auto soft = [&](double r) { return r <= base ? r : base + (hi - base) * (1 - std::exp(-(r - base) / (hi - base))); };
  if (reach > own) reach = own + soft(reach) - soft(own);
  // And a leg the take holds straight keeps its reach (see bent_of).
  reach = own + (reach - own) * bent;
  reach = std::clamp(reach, lo, hi);
  // The knee on the circle of points a thigh from the hip and a shin from the foot, on the side
  // the take bends it to.
  const double along = (thigh * thigh - shin * shin + reach * reach) / (2 * reach);
  const double out = std::sqrt(std::max(0.0, thigh * thigh - along * along));
  // The leg's plane is the take's (its normal from hip, knee and foot), turned with the foot:
  // the knee keeps its side however far the foot moves, where projecting the take's knee onto
  // the new hip-foot line would flip it once the foot passes under it.
  V3 normal = cross(ankle - hip, knee - hip);
  if (norm(normal) < 1e-6 * thigh * shin) normal = bend;  // a straight leg: the last frame's plane
  V3 side = cross(normal, u);
  if (norm(side) < 1e-9) {  // a straight leg with no history: any side will do
    side = cross(u, V3{1, 0, 0});
    if (norm(side) < 1e-3) side = cross(u, V3{0, 1, 0});
  }
  if (norm(normal) >= 1e-6 * thigh * shin) bend = (1.0 / norm(normal)) * normal;
  side = (1.0 / norm(side)) * side;
  const V3 new_ankle = hip + reach * u;
  const V3 knee_move = (hip + along * u + out * side) - knee;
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
  const Ramps ramps{limit, fps, min_ramp, max_ramp};

  std::vector<char> changed(size_t(take.frames), 0);
  for (const LegContacts& leg : report.legs) {
    const LegChain& c = leg.leg;
    std::vector<std::vector<Plant>> plants;  // per point of leg.foot
    std::vector<Pull> pulls;
    for (size_t k = 0; k < leg.foot.size(); ++k) {
      plants.push_back(plants_of(original, leg.foot[k], leg.planted[k], spans, ramps));
      pulls.push_back(pull_of(original, leg.foot[k], plants.back()));
      report.contacts += int(plants.back().size());
    }
    const std::vector<char> foot = subtree(parents, c.ankle);
    std::vector<char> with_knee = subtree(parents, c.knee);  // the knee, and what hangs from it alone
    for (size_t i = 0; i < with_knee.size(); ++i)
      if (foot[i]) with_knee[i] = 0;

    V3 bend;
    const std::vector<double> bent = bent_of(original, c);
    const bool has_toe = leg.foot.size() > 1;
    for (int f = 0; f < take.frames; ++f) {
      const double wa = pulls[0].weight[size_t(f)], wt = has_toe ? pulls[1].weight[size_t(f)] : 0.0;
      if (wa <= 0 && wt <= 0) continue;  // no correction either (a ramp ends at none)
      if (!all_valid(original, f, {c.hip, c.knee, c.ankle}) || (has_toe && !original.is_valid(f, c.toe))) continue;
      const V3 ankle = get(original, f, c.ankle);
      const V3 toe = has_toe ? get(original, f, c.toe) : ankle;
      // Each point toward its own lock, and as far as it is not locked, along with the other's.
      const V3 own_a = pulls[0].correction[size_t(f)];
      const V3 own_t = has_toe ? pulls[1].correction[size_t(f)] : V3{};
      const V3 ankle_to = ankle + own_a + (1 - wa) * own_t;
      const V3 toe_to = toe + own_t + (1 - wt) * own_a;
      if (place_foot(take, original, f, c, ankle_to, toe_to, bent[size_t(f)], has_toe, foot, with_knee, bend, report.out_of_reach))
        changed[size_t(f)] = 1;
    }

    // The pop check's frames: each ramp and two frames either side of it and of the edge.
    std::vector<char> edge(size_t(take.frames), 0);
    for (const std::vector<Plant>& point_plants : plants)
      for (const Plant& p : point_plants) {
        for (int f = p.begin - p.ramp_in - 2; f <= p.begin + 2; ++f)
          if (f >= 0 && f < take.frames) edge[size_t(f)] = 1;
        for (int f = p.end - 3; f <= p.end + p.ramp_out + 1; ++f)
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

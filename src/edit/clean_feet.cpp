// Locks each foot contact in place with two-bone IK on the leg, blended in and out.
#include "edit/clean_feet.h"

#include <algorithm>
#include <cmath>

#include "edit/leg_ik.h"
#include "eval/motion_metrics.h"
#include "motion/error.h"

namespace choreo {

namespace {

using ik::V3;
using ik::get;
using ik::norm;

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
    const ik::LegIk moved = ik::leg_ik(take, c);
    const std::vector<char>& foot = moved.foot;
    const std::vector<char>& with_knee = moved.with_knee;

    V3 bend;
    const std::vector<double> bent = ik::bent_of(original, c);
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
      // The foot keeps the turn the take gives it (turning it toward the toe's lock, whose ramps
      // run on their own schedule, swung the toe 3x the take's 95th-percentile acceleration).
      if (ik::place_foot(take, original, f, moved, ankle_to, toe_to, bent[size_t(f)], /*turn_foot=*/false,
                         bend, report.out_of_reach))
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

// Two-bone IK on a leg for one frame.
#include "edit/leg_ik.h"

#include <algorithm>

namespace choreo::ik {

namespace {

void add(Motion& m, int f, int p, V3 d) {
  float* x = m.at(f, p);
  x[0] = float(x[0] + d.x), x[1] = float(x[1] + d.y), x[2] = float(x[2] + d.z);
}

// The rotation that turns unit vector a onto unit vector b by the shortest way, applied to v.
V3 turn(V3 a, V3 b, V3 v) {
  const V3 axis = cross(a, b);
  const double c = dot(a, b);
  if (c < -0.999999) return v;  // opposite: no single shortest turn (a foot never flips so)
  // Rodrigues with sin and 1 - cos folded in: v' = v c + (k × v) + k (k · v) / (1 + c).
  return c * v + cross(axis, v) + (dot(axis, v) / (1 + c)) * axis;
}

}  // namespace

LegIk leg_ik(const Motion& take, const LegChain& chain) {
  LegIk leg;
  leg.chain = chain;
  leg.foot = subtree_of(*take.skeleton, chain.ankle);
  leg.with_knee = subtree_of(*take.skeleton, chain.knee);
  for (size_t i = 0; i < leg.with_knee.size(); ++i)
    if (leg.foot[i]) leg.with_knee[i] = 0;
  return leg;
}

double leg_bent(const Motion& m, int f, const LegChain& c) {
  if (!m.is_valid(f, c.hip) || !m.is_valid(f, c.knee) || !m.is_valid(f, c.ankle)) return 1.0;
  const V3 hip = get(m, f, c.hip), knee = get(m, f, c.knee), ankle = get(m, f, c.ankle);
  const double own = norm(ankle - hip), shorter = std::min(norm(knee - hip), norm(ankle - knee));
  if (own <= 0 || shorter <= 0) return 1.0;
  const V3 u = (1.0 / own) * (ankle - hip);
  // Squared: near straight a knee moves as 1 / its distance from the line, and a linear ramp
  // still let a generated leg swinging through straight throw its knee 4 cm in a frame.
  const double b = std::min(1.0, norm((knee - hip) - dot(knee - hip, u) * u) / (0.2 * shorter));
  return b * b;
}

std::vector<double> bent_of(const Motion& m, const LegChain& c) {
  std::vector<double> raw(size_t(m.frames), 1.0);
  for (int f = 0; f < m.frames; ++f) raw[size_t(f)] = leg_bent(m, f, c);
  // The least over 0.2 s either side, then its mean over the same: never above a frame's own,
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

bool place_foot(Motion& take, const Motion& original, int f, const LegIk& leg, V3 ankle_to, V3 toe_to,
                double bent, bool turn_foot, V3& bend, int& out_of_reach) {
  const LegChain& c = leg.chain;
  const std::vector<char>& foot = leg.foot;
  const std::vector<char>& with_knee = leg.with_knee;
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

}  // namespace choreo::ik

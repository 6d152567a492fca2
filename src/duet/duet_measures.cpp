#include "duet/duet_measures.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "motion/body_regions.h"
#include "motion/error.h"
#include "preprocess/axes.h"
#include "preprocess/facing.h"

namespace choreo {
namespace {

float wrap_angle(double a) { return float(a - 2 * M_PI * std::round(a / (2 * M_PI))); }

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Horizontal travel speed per frame (units/s), smoothed over about a quarter second: capture
// noise at 120 fps would otherwise dominate a correlation of speeds.
std::vector<float> travel_speed(const DancerTrack& t, float fps) {
  const int n = int(t.ca.size());
  std::vector<float> raw(n, 0.0f), out(n, 0.0f);
  for (int f = 1; f < n; ++f) raw[f] = std::hypot(t.ca[f] - t.ca[f - 1], t.cb[f] - t.cb[f - 1]) * fps;
  if (n > 1) raw[0] = raw[1];
  const int half = std::max(1, int(std::lround(fps * 0.125)));
  for (int f = 0; f < n; ++f) {
    double sum = 0;
    int count = 0;
    for (int g = std::max(0, f - half); g <= std::min(n - 1, f + half); ++g) sum += raw[g], ++count;
    out[f] = float(sum / count);
  }
  return out;
}

double pearson(const std::vector<float>& a, const std::vector<float>& b, int lag) {
  // a(t) against b(t + lag) over the frames both have.
  const int n = int(a.size());
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  int count = 0;
  for (int t = std::max(0, -lag); t < n && t + lag < n; ++t) {
    const double x = a[t], y = b[t + lag];
    sa += x, sb += y, saa += x * x, sbb += y * y, sab += x * y, ++count;
  }
  if (count < 3) return 0.0;
  const double va = saa - sa * sa / count, vb = sbb - sb * sb / count;
  if (va <= 1e-12 || vb <= 1e-12) return 0.0;
  return (sab - sa * sb / count) / std::sqrt(va * vb);
}

}  // namespace

DancerPlace dancer_place(const Motion& take, const FacingGroups& groups) {
  DancerPlace d;
  d.yaw = facing_yaws(take, groups.left, groups.right);
  const auto [a, b] = rotation_plane(take.up);
  const double n = double(groups.left.size() + groups.right.size());
  for (int f = 0; f < take.frames; ++f) {
    double ca = 0, cb = 0;
    for (const std::vector<int>* side : {&groups.left, &groups.right})
      for (int p : *side) ca += take.at(f, p)[a], cb += take.at(f, p)[b];
    d.ca.push_back(float(ca / n));
    d.cb.push_back(float(cb / n));
  }
  return d;
}

float body_height(const Motion& take) {
  const int up = up_index(take.up);
  std::vector<float> extents;
  for (int f = 0; f < take.frames; ++f) {
    float lo = 1e30f, hi = -1e30f;
    for (int p = 0; p < take.points; ++p)
      if (take.is_valid(f, p)) lo = std::min(lo, take.at(f, p)[up]), hi = std::max(hi, take.at(f, p)[up]);
    if (hi > lo) extents.push_back(hi - lo);
  }
  if (extents.empty()) return 0.0f;
  std::nth_element(extents.begin(), extents.begin() + extents.size() / 2, extents.end());
  return extents[extents.size() / 2];
}

DancerTrack dancer_track(const Motion& take, const std::string& what) {
  DancerTrack t;
  static_cast<DancerPlace&>(t) = dancer_place(take, require_facing_groups(take, what));
  std::vector<int> torso;
  for (const std::string& region : regions_of(take))
    if (region == "torso") torso = resolve_region(take, "torso");
  if (torso.empty())
    for (int p = 0; p < take.points; ++p) torso.push_back(p);
  for (int p = 0; p < take.points; ++p) {
    const std::string n = lower(take.names[p]);
    if (n.find("hand") != std::string::npos || n.find("wrist") != std::string::npos) t.hands.push_back(p);
  }
  for (int f = 0; f < take.frames; ++f) {
    Vec3 c{0, 0, 0};
    for (int p : torso)
      for (int k = 0; k < 3; ++k) c[k] += take.at(f, p)[k] / float(torso.size());
    t.torso.push_back(c);
  }
  t.height = body_height(take);
  return t;
}

DuetFrames duet_frames(const Motion& lead, const Motion& follow) {
  if (lead.frames != follow.frames || lead.fps != follow.fps)
    throw_bad_argument(fmt::format("a couple's takes must be frame-synchronised: the lead has {} frames at "
                                   "{:g} fps, the follower {} at {:g}",
                                   lead.frames, lead.fps, follow.frames, follow.fps));
  const DancerTrack l = dancer_track(lead, "the lead"), g = dancer_track(follow, "the follower");
  DuetFrames d;
  d.fps = lead.fps;
  d.height = 0.5f * (l.height + g.height);
  const double forward = forward_angle(lead.up);
  for (int f = 0; f < lead.frames; ++f) {
    const double phi = l.yaw[f] + forward;
    const double da = g.ca[f] - l.ca[f], db = g.cb[f] - l.cb[f];
    d.forward.push_back(float(da * std::cos(phi) + db * std::sin(phi)));
    d.side.push_back(float(-da * std::sin(phi) + db * std::cos(phi)));
    d.facing.push_back(wrap_angle(g.yaw[f] - l.yaw[f]));
    double torso = 0;
    for (int k = 0; k < 3; ++k) torso += std::pow(double(l.torso[f][k]) - g.torso[f][k], 2);
    d.torso_distance.push_back(float(std::sqrt(torso)));
    if (!l.hands.empty() && !g.hands.empty()) {
      double best = 1e30;
      for (int p : l.hands)
        for (int q : g.hands) {
          double s = 0;
          for (int k = 0; k < 3; ++k) s += std::pow(double(lead.at(f, p)[k]) - follow.at(f, q)[k], 2);
          best = std::min(best, s);
        }
      d.hand_distance.push_back(float(std::sqrt(best)));
    }
  }
  d.lead_speed = travel_speed(l, lead.fps);
  d.follow_speed = travel_speed(g, lead.fps);
  return d;
}

DuetMeasures duet_measures(const DuetFrames& d) {
  DuetMeasures m;
  m.frames = d.frames();
  if (m.frames == 0) return m;
  double distance = 0, bc = 0, bs = 0, facing = 0, clash = 0, hold = 0;
  for (int f = 0; f < m.frames; ++f) {
    const double r = std::hypot(d.forward[f], d.side[f]);
    distance += r;
    if (r > 1e-9) bc += d.forward[f] / r, bs += d.side[f] / r;
    facing += std::abs(d.facing[f]);
    clash += d.torso_distance[f] < kClashFraction * d.height;
    if (!d.hand_distance.empty()) hold += d.hand_distance[f] < kReachFraction * d.height;
  }
  m.distance = distance / m.frames;
  m.bearing_deg = std::atan2(bs, bc) * 180 / M_PI;
  m.facing_deg = facing / m.frames * 180 / M_PI;
  m.clash = clash / m.frames;
  if (!d.hand_distance.empty()) m.hand_hold = hold / m.frames;
  const int max_lag = int(std::lround(kCouplingMaxLagSeconds * d.fps));
  m.coupling = -2;
  for (int lag = -max_lag; lag <= max_lag; ++lag) {
    const double r = pearson(d.lead_speed, d.follow_speed, lag);
    if (r > m.coupling) m.coupling = r, m.coupling_lag_s = lag / double(d.fps);
  }
  return m;
}

PlacementError placement_error(const DuetFrames& a, const DuetFrames& b) {
  PlacementError e;
  const int n = std::min(a.frames(), b.frames());
  if (n == 0) return e;
  for (int f = 0; f < n; ++f) {
    e.position += std::hypot(a.forward[f] - b.forward[f], a.side[f] - b.side[f]);
    e.facing_deg += std::abs(wrap_angle(a.facing[f] - b.facing[f]));
  }
  e.position /= n;
  e.facing_deg = e.facing_deg / n * 180 / M_PI;
  return e;
}

nlohmann::json to_json(const DuetMeasures& m) {
  nlohmann::json j = {{"frames", m.frames},         {"distance", m.distance},
                      {"bearing_deg", m.bearing_deg}, {"facing_deg", m.facing_deg},
                      {"clash", m.clash},           {"coupling", m.coupling},
                      {"coupling_lag_s", m.coupling_lag_s}};
  j["hand_hold"] = m.hand_hold ? nlohmann::json(*m.hand_hold) : nlohmann::json(nullptr);
  return j;
}

nlohmann::json to_json(const PlacementError& e) {
  return {{"position", e.position}, {"facing_deg", e.facing_deg}};
}

}  // namespace choreo

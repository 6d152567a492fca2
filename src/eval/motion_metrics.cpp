// Body integrity, dynamics, stagnation, source distance, diversity and foot skating.
#include "eval/motion_metrics.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>

#include "motion/body_regions.h"
#include "motion/error.h"
#include "motion/presets.h"
#include "preprocess/axes.h"
#include "preprocess/canonical.h"

namespace choreo {

namespace {

double fps_of(const Motion& m) { return m.fps > 0 ? m.fps : 30.0; }

bool group_valid(const Motion& m, int f, const std::vector<int>& g) {
  for (int p : g)
    if (!m.is_valid(f, p)) return false;
  return true;
}

void group_mean(const Motion& m, int f, const std::vector<int>& g, double* out) {
  out[0] = out[1] = out[2] = 0;
  for (int p : g)
    for (int k = 0; k < 3; ++k) out[k] += m.at(f, p)[k];
  for (int k = 0; k < 3; ++k) out[k] /= double(g.size());
}

// Length of edge e at frame f; negative when a point of either group is not observed.
double edge_length(const Motion& m, int f, const Edge& e) {
  if (!group_valid(m, f, e.from) || !group_valid(m, f, e.to)) return -1.0;
  double a[3], b[3];
  group_mean(m, f, e.from, a);
  group_mean(m, f, e.to, b);
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

// Per edge: std/mean of its length over the frames where both groups are observed, and the
// mean length itself.
void bone_spreads(const Motion& m, const std::vector<Edge>& edges, std::vector<double>* spread,
                  std::vector<double>* length) {
  spread->clear();
  length->clear();
  for (const Edge& e : edges) {
    double sum = 0, sum2 = 0;
    int n = 0;
    for (int f = 0; f < m.frames; ++f) {
      const double len = edge_length(m, f, e);
      if (len < 0) continue;
      sum += len, sum2 += len * len, ++n;
    }
    length->push_back(n ? sum / n : 0.0);
    if (n < 2 || sum <= 0) {
      spread->push_back(0.0);
      continue;
    }
    const double mean = sum / n;
    const double var = std::max(0.0, sum2 / n - mean * mean);
    spread->push_back(std::sqrt(var) / mean);
  }
}

// Points that do not move in (at least 90 % of) the takes, like Bandai-Namco's joint_Root at the
// origin while the hips travel: a "bone" to such a point is not part of the body.
std::vector<char> static_points_of(const std::vector<const Motion*>& takes, int points) {
  std::vector<int> still(size_t(points), 0);
  for (const Motion* m : takes) {
    double size = 0;
    std::vector<double> range(size_t(points), 0.0);
    for (int p = 0; p < points; ++p) {
      double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
      for (int f = 0; f < m->frames; ++f) {
        if (!m->is_valid(f, p)) continue;
        for (int k = 0; k < 3; ++k)
          lo[k] = std::min(lo[k], double(m->at(f, p)[k])), hi[k] = std::max(hi[k], double(m->at(f, p)[k]));
      }
      for (int k = 0; k < 3; ++k)
        if (hi[k] >= lo[k]) range[size_t(p)] = std::max(range[size_t(p)], hi[k] - lo[k]);
      size = std::max(size, range[size_t(p)]);
    }
    for (int p = 0; p < points; ++p)
      if (m->frames > 1 && range[size_t(p)] <= 1e-6 * size) ++still[size_t(p)];
  }
  std::vector<char> out(size_t(points), 0);
  for (int p = 0; p < points; ++p) out[size_t(p)] = still[size_t(p)] * 10 >= int(takes.size()) * 9;
  return out;
}

double floored_mean(const std::vector<double>& spreads, double floor) {
  if (spreads.empty()) return floor;
  double s = 0;
  for (double v : spreads) s += std::max(v, floor);
  return s / double(spreads.size());
}

// |Δ^order x| * fps^order averaged over points and the frames where every sample is observed.
double mean_difference_norm(const Motion& m, int order) {
  static const double kBinom[4][4] = {{1, 0, 0, 0}, {1, -1, 0, 0}, {1, -2, 1, 0}, {1, -3, 3, -1}};
  const double scale = std::pow(fps_of(m), order);
  double sum = 0;
  long long n = 0;
  for (int f = 0; f + order < m.frames; ++f)
    for (int p = 0; p < m.points; ++p) {
      bool ok = true;
      for (int i = 0; i <= order && ok; ++i) ok = m.is_valid(f + i, p);
      if (!ok) continue;
      double d[3] = {0, 0, 0};
      for (int i = 0; i <= order; ++i) {
        const float* x = m.at(f + order - i, p);
        for (int k = 0; k < 3; ++k) d[k] += kBinom[order][i] * x[k];
      }
      sum += std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) * scale;
      ++n;
    }
  return n ? sum / double(n) : 0.0;
}

// Per transition f -> f+1: the mean speed of the points observed at both frames.
std::vector<double> frame_speeds(const Motion& m) {
  std::vector<double> out;
  const double fps = fps_of(m);
  for (int f = 0; f + 1 < m.frames; ++f) {
    double sum = 0;
    int n = 0;
    for (int p = 0; p < m.points; ++p) {
      if (!m.is_valid(f, p) || !m.is_valid(f + 1, p)) continue;
      const float* a = m.at(f, p);
      const float* b = m.at(f + 1, p);
      double d2 = 0;
      for (int k = 0; k < 3; ++k) d2 += (double(b[k]) - a[k]) * (double(b[k]) - a[k]);
      sum += std::sqrt(d2) * fps, ++n;
    }
    out.push_back(n ? sum / n : 0.0);
  }
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

// Mean horizontal speed of the feet over transitions where the foot is in contact at both ends.
std::optional<double> foot_skating_of(const Motion& m, const std::vector<int>& feet,
                                      double contact_fraction) {
  if (feet.empty() || m.frames < 2) return std::nullopt;
  const int up = up_index(m.up);
  const auto h = horizontal_axes(m.up);
  std::vector<double> foot_heights, all_heights;
  for (int f = 0; f < m.frames; ++f)
    for (int p = 0; p < m.points; ++p) {
      if (!m.is_valid(f, p)) continue;
      all_heights.push_back(m.at(f, p)[up]);
      if (std::find(feet.begin(), feet.end(), p) != feet.end()) foot_heights.push_back(m.at(f, p)[up]);
    }
  if (foot_heights.empty()) return std::nullopt;
  const double ground = percentile(foot_heights, 0.05);
  const double height = percentile(all_heights, 0.95) - ground;
  const double contact = ground + contact_fraction * std::max(height, 0.0);
  const double fps = fps_of(m);
  double sum = 0;
  long long n = 0;
  for (int p : feet)
    for (int f = 0; f + 1 < m.frames; ++f) {
      if (!m.is_valid(f, p) || !m.is_valid(f + 1, p)) continue;
      const float* a = m.at(f, p);
      const float* b = m.at(f + 1, p);
      if (a[up] > contact || b[up] > contact) continue;
      const double d0 = double(b[h[0]]) - a[h[0]], d1 = double(b[h[1]]) - a[h[1]];
      sum += std::sqrt(d0 * d0 + d1 * d1) * fps, ++n;
    }
  if (n == 0) return 0.0;
  return sum / double(n);
}

// The angle at j.b in degrees at frame f; negative when a point is not observed or an edge has
// no length.
double joint_angle(const Motion& m, int f, const JointRange& j) {
  if (!group_valid(m, f, j.a) || !group_valid(m, f, j.b) || !group_valid(m, f, j.c)) return -1.0;
  double a[3], b[3], c[3];
  group_mean(m, f, j.a, a);
  group_mean(m, f, j.b, b);
  group_mean(m, f, j.c, c);
  double dot = 0, na = 0, nc = 0;
  for (int k = 0; k < 3; ++k) {
    dot += (a[k] - b[k]) * (c[k] - b[k]);
    na += (a[k] - b[k]) * (a[k] - b[k]);
    nc += (c[k] - b[k]) * (c[k] - b[k]);
  }
  if (na <= 0 || nc <= 0) return -1.0;
  return std::acos(std::clamp(dot / std::sqrt(na * nc), -1.0, 1.0)) * 180.0 / M_PI;
}

// Every pair of edges that share an end, both at least min_fraction of the longest edge (by
// mean length); the range is left open until the reference's angles fill it.
std::vector<JointRange> joints_of(const std::vector<Edge>& edges, const std::vector<double>& length,
                                  double min_fraction) {
  const double longest = length.empty() ? 0.0 : *std::max_element(length.begin(), length.end());
  std::vector<JointRange> out;
  for (size_t i = 0; i < edges.size(); ++i)
    for (size_t k = i + 1; k < edges.size(); ++k) {
      if (length[i] < min_fraction * longest || length[k] < min_fraction * longest) continue;
      const std::vector<int>* ends_i[2] = {&edges[i].from, &edges[i].to};
      const std::vector<int>* ends_k[2] = {&edges[k].from, &edges[k].to};
      for (int x = 0; x < 2; ++x)
        for (int y = 0; y < 2; ++y)
          if (*ends_i[x] == *ends_k[y] && *ends_i[1 - x] != *ends_k[1 - y])
            out.push_back({*ends_i[1 - x], *ends_i[x], *ends_k[1 - y]});
    }
  return out;
}

double safe_ratio(double a, double b) { return b > 0 ? a / b : (a > 0 ? INFINITY : 1.0); }

double mean_point_distance(const Motion& a, int a_start, const Motion& b, int b_start, int frames) {
  double sum = 0;
  long long n = 0;
  for (int f = 0; f < frames; ++f)
    for (int p = 0; p < a.points; ++p) {
      if (!a.is_valid(a_start + f, p) || !b.is_valid(b_start + f, p)) continue;
      const float* x = a.at(a_start + f, p);
      const float* y = b.at(b_start + f, p);
      double d2 = 0;
      for (int k = 0; k < 3; ++k) d2 += (double(x[k]) - y[k]) * (double(x[k]) - y[k]);
      sum += std::sqrt(d2), ++n;
    }
  return n ? sum / double(n) : 0.0;
}

}  // namespace

std::vector<Edge> integrity_edges(const Motion& m) {
  if (!m.edges.empty()) return m.edges;
  if (m.skeleton) return edges_from_skeleton(*m.skeleton);
  return {};
}

std::vector<int> foot_points(const Motion& m) {
  static const char* kWords[] = {"foot", "toe", "ankle", "heel", "hel"};
  std::vector<int> out;
  for (int p = 0; p < m.points && p < int(m.names.size()); ++p) {
    std::string lower = m.names[p];
    for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
    for (const char* w : kWords) {
      // "hel" only as the Vicon heel marker (LHEL/RHEL), not inside other words.
      if (std::string(w) == "hel" ? (lower == "lhel" || lower == "rhel")
                                  : lower.find(w) != std::string::npos) {
        out.push_back(p);
        break;
      }
    }
  }
  return out;
}

std::optional<double> foot_skating(const Motion& m, const MotionEvalOptions& options) {
  return foot_skating_of(m, foot_points(m), options.contact_fraction);
}

std::optional<double> physical_foot_contact(const Motion& m) {
  const std::vector<LegChain> legs = leg_chains(m);
  if (legs.size() < 2 || m.frames < 3) return std::nullopt;
  const std::vector<int>& parents = m.skeleton->parents;
  // The joint both legs hang from: the deepest common ancestor of the two hip joints.
  std::vector<char> above_left(size_t(m.points), 0);
  for (int j = parents[size_t(legs[0].hip)]; j >= 0; j = parents[size_t(j)]) above_left[size_t(j)] = 1;
  int pelvis = parents[size_t(legs[1].hip)];
  while (pelvis >= 0 && !above_left[size_t(pelvis)]) pelvis = parents[size_t(pelvis)];
  if (pelvis < 0) return std::nullopt;
  const double metres = millimetres_per_unit(m.unit) > 0 ? millimetres_per_unit(m.unit) / 1000.0 : 1.0;
  const double fps = fps_of(m);
  const int up = up_index(m.up);
  const auto h = horizontal_axes(m.up);
  // EDGE's foot "speeds" are displacements over one of its 30 fps frames.
  constexpr double kEdgeFrame = 1.0 / 30.0;
  std::vector<double> push, feet;
  for (int t = 1; t + 1 < m.frames; ++t) {
    if (!m.is_valid(t - 1, pelvis) || !m.is_valid(t, pelvis) || !m.is_valid(t + 1, pelvis)) continue;
    double a[3];
    for (int k = 0; k < 3; ++k)
      a[k] = (double(m.at(t + 1, pelvis)[k]) - 2.0 * m.at(t, pelvis)[k] + m.at(t - 1, pelvis)[k]) * fps * fps * metres;
    a[up] = std::max(a[up], 0.0);
    double product = 1.0;
    bool ok = true;
    for (int l = 0; l < 2 && ok; ++l) {
      double slowest = INFINITY;
      for (int p : {legs[size_t(l)].ankle, legs[size_t(l)].toe}) {
        if (p < 0 || !m.is_valid(t, p) || !m.is_valid(t + 1, p)) continue;
        const double d0 = double(m.at(t + 1, p)[h[0]]) - m.at(t, p)[h[0]];
        const double d1 = double(m.at(t + 1, p)[h[1]]) - m.at(t, p)[h[1]];
        slowest = std::min(slowest, std::sqrt(d0 * d0 + d1 * d1) * fps * metres * kEdgeFrame);
      }
      ok = std::isfinite(slowest);
      product *= ok ? slowest : 0.0;
    }
    if (!ok) continue;
    push.push_back(std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]));
    feet.push_back(product);
  }
  if (push.empty()) return std::nullopt;
  const double largest = *std::max_element(push.begin(), push.end());
  if (largest <= 0) return 0.0;  // a pelvis that never accelerates needs no foot to push it
  double sum = 0;
  for (size_t i = 0; i < push.size(); ++i) sum += push[i] / largest * feet[i];
  return sum / double(push.size()) * 10000.0;
}

TakeStats take_stats(const Motion& m, const std::vector<Edge>& edges, const std::vector<int>& feet,
                     const MotionEvalOptions& options) {
  TakeStats s;
  s.frames = m.frames;
  bone_spreads(m, edges, &s.bone_spread, &s.bone_length);
  s.mean_bone_spread = floored_mean(s.bone_spread, options.spread_floor);
  s.raw_bone_spread = floored_mean(s.bone_spread, 0.0);
  s.mean_speed = mean_difference_norm(m, 1);
  s.mean_acceleration = mean_difference_norm(m, 2);
  s.mean_jerk = mean_difference_norm(m, 3);
  s.median_frame_speed = median(frame_speeds(m));
  s.foot_skating = foot_skating_of(m, feet, options.contact_fraction);
  s.pfc = physical_foot_contact(m);
  return s;
}

ReferenceStats reference_stats(const std::vector<const Motion*>& takes,
                               const MotionEvalOptions& options) {
  if (takes.empty()) throw_bad_argument("eval-motion: no reference takes");
  ReferenceStats r;
  r.options = options;
  const Motion& first = *takes.front();
  r.points = first.points;
  r.names = first.names;
  for (const Motion* m : takes) {
    require_same_points(*m, r.points, r.names, "reference take", "the reference");
    if (r.edges.empty()) r.edges = integrity_edges(*m);
  }
  const std::vector<char> still = static_points_of(takes, r.points);
  std::vector<Edge> body_edges;
  for (const Edge& e : r.edges) {
    bool touches = false;
    for (int p : e.from) touches = touches || still[size_t(p)];
    for (int p : e.to) touches = touches || still[size_t(p)];
    if (!touches) body_edges.push_back(e);
  }
  r.edges = body_edges;
  r.feet = foot_points(first);
  // Frame-weighted means of the per-take numbers; the median speed over all transitions.
  double w_total = 0;
  std::vector<double> speeds;
  int skating_takes = 0, pfc_takes = 0;
  double skating = 0, pfc = 0;
  r.stats.bone_spread.assign(r.edges.size(), 0.0);
  r.stats.bone_length.assign(r.edges.size(), 0.0);
  for (const Motion* m : takes) {
    TakeStats t = take_stats(*m, r.edges, r.feet, options);
    const double w = std::max(1, m->frames);
    w_total += w;
    r.stats.frames += m->frames;
    for (size_t e = 0; e < r.edges.size(); ++e) {
      r.stats.bone_spread[e] += w * t.bone_spread[e];
      r.stats.bone_length[e] += w * t.bone_length[e];
    }
    r.stats.mean_speed += w * t.mean_speed;
    r.stats.mean_acceleration += w * t.mean_acceleration;
    r.stats.mean_jerk += w * t.mean_jerk;
    auto fs = frame_speeds(*m);
    speeds.insert(speeds.end(), fs.begin(), fs.end());
    if (t.foot_skating) skating += *t.foot_skating, ++skating_takes;
    if (t.pfc) pfc += *t.pfc, ++pfc_takes;
  }
  for (double& v : r.stats.bone_spread) v /= w_total;
  for (double& v : r.stats.bone_length) v /= w_total;
  r.stats.mean_bone_spread = floored_mean(r.stats.bone_spread, options.spread_floor);
  r.stats.raw_bone_spread = floored_mean(r.stats.bone_spread, 0.0);
  r.stats.mean_speed /= w_total;
  r.stats.mean_acceleration /= w_total;
  r.stats.mean_jerk /= w_total;
  r.stats.median_frame_speed = median(speeds);
  if (skating_takes) r.stats.foot_skating = skating / skating_takes;
  if (pfc_takes) r.stats.pfc = pfc / pfc_takes;
  r.joints = joints_of(r.edges, r.stats.bone_length, options.joint_min_bone);
  for (JointRange& j : r.joints) {
    std::vector<double> angles;
    for (const Motion* m : takes)
      for (int f = 0; f < m->frames; ++f) {
        const double a = joint_angle(*m, f, j);
        if (a >= 0) angles.push_back(a);
      }
    j.low_deg = percentile(angles, options.joint_quantile);
    j.high_deg = angles.empty() ? 180.0 : percentile(angles, 1.0 - options.joint_quantile);
  }
  r.features = kinetic_features(takes, options.kinetic);
  // Real against real: every other take, or the two halves of a single take.
  std::vector<const Motion*> half_a, half_b;
  std::vector<Motion> halves;
  if (takes.size() >= 2) {
    for (size_t i = 0; i < takes.size(); ++i) (i % 2 ? half_b : half_a).push_back(takes[i]);
  } else {
    const Motion& m = *takes.front();
    halves.push_back(m.slice(0, m.frames / 2));
    halves.push_back(m.slice(m.frames / 2, m.frames));
    half_a.push_back(&halves[0]);
    half_b.push_back(&halves[1]);
  }
  const KineticFeatures fa = kinetic_features(half_a, options.kinetic);
  const KineticFeatures fb = kinetic_features(half_b, options.kinetic);
  if (fa.windows > 0 && fb.windows > 0) r.fid_k_baseline = kinetic_fid(fa, fb);
  return r;
}

MotionEvaluation evaluate_motion(const Motion& generated, const ReferenceStats& reference) {
  require_same_points(generated, reference.points, reference.names, "generated take",
                      "the reference");
  const MotionEvalOptions& o = reference.options;
  MotionEvaluation e;
  e.frames = generated.frames;
  e.stats = take_stats(generated, reference.edges, reference.feet, o);
  e.bone_length_spread_ratio = e.stats.mean_bone_spread / reference.stats.mean_bone_spread;
  if (generated.frames > 0 && !reference.edges.empty()) {
    int off = 0;
    for (int f = 0; f < generated.frames; ++f)
      for (size_t k = 0; k < reference.edges.size(); ++k) {
        const double len = edge_length(generated, f, reference.edges[k]);
        const double ref = reference.stats.bone_length[k];
        if (len < 0 || ref <= 0) continue;
        if (len > 1.5 * ref || len < ref / 1.5) {
          ++off;
          break;
        }
      }
    e.bone_off_fraction = double(off) / generated.frames;
  }
  if (!reference.joints.empty()) {
    int off = 0, seen = 0;
    for (int f = 0; f < generated.frames; ++f) {
      bool any = false, bent = false;
      for (const JointRange& j : reference.joints) {
        const double a = joint_angle(generated, f, j);
        if (a < 0) continue;
        any = true;
        bent = bent || a < j.low_deg - o.joint_margin_deg || a > j.high_deg + o.joint_margin_deg;
      }
      seen += any;
      off += bent;
    }
    if (seen > 0) e.joint_off_fraction = double(off) / seen;
  }
  e.speed_ratio = safe_ratio(e.stats.mean_speed, reference.stats.mean_speed);
  e.acceleration_ratio = safe_ratio(e.stats.mean_acceleration, reference.stats.mean_acceleration);
  e.jerk_ratio = safe_ratio(e.stats.mean_jerk, reference.stats.mean_jerk);
  const auto speeds = frame_speeds(generated);
  const double threshold = o.stagnation_fraction * reference.stats.median_frame_speed;
  if (!speeds.empty()) {
    size_t still = 0;
    for (double s : speeds) still += s <= threshold ? 1 : 0;
    e.stagnation = double(still) / double(speeds.size());
  }
  KineticFeatures g = kinetic_features({&generated}, o.kinetic);
  if (g.windows > 0 && reference.features.windows > 0) e.fid_k = kinetic_fid(g, reference.features);
  e.fid_k_baseline = reference.fid_k_baseline;
  e.foot_skating = e.stats.foot_skating;
  if (e.foot_skating && reference.stats.foot_skating)
    e.foot_skating_ratio = safe_ratio(*e.foot_skating, *reference.stats.foot_skating);
  e.foot_skating_reference = reference.stats.foot_skating;
  e.pfc = e.stats.pfc;
  e.pfc_reference = reference.stats.pfc;
  if (e.pfc && e.pfc_reference) e.pfc_ratio = safe_ratio(*e.pfc, *e.pfc_reference);
  return e;
}

double distance_to_source(const Motion& generated, const Motion& source, int start) {
  if (generated.points != source.points)
    throw_bad_argument("distance to source: the generated take has " +
                       std::to_string(generated.points) + " points, the source has " +
                       std::to_string(source.points));
  if (start < 0 || start >= source.frames)
    throw_bad_argument("distance to source: start frame " + std::to_string(start) +
                       " is outside the source's " + std::to_string(source.frames) + " frames");
  const int frames = std::min(generated.frames, source.frames - start);
  return mean_point_distance(generated, 0, source, start, frames);
}

double diversity(const std::vector<const Motion*>& takes, bool poses_only) {
  if (takes.size() < 2) throw_bad_argument("diversity needs at least 2 takes");
  if (poses_only) {
    std::vector<Motion> centred;
    for (const Motion* m : takes) {
      centred.push_back(*m);
      center_frames(centred.back());
    }
    std::vector<const Motion*> ptrs;
    for (const Motion& m : centred) ptrs.push_back(&m);
    return diversity(ptrs, false);
  }
  double sum = 0;
  int pairs = 0;
  for (size_t i = 0; i < takes.size(); ++i)
    for (size_t j = i + 1; j < takes.size(); ++j) {
      if (takes[i]->points != takes[j]->points)
        throw_bad_argument("diversity: takes " + std::to_string(i) + " and " + std::to_string(j) +
                           " have different point counts");
      const int frames = std::min(takes[i]->frames, takes[j]->frames);
      sum += mean_point_distance(*takes[i], 0, *takes[j], 0, frames), ++pairs;
    }
  return sum / pairs;
}

nlohmann::json to_json(const MotionEvaluation& e) {
  auto opt = [](const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  auto finite = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j;
  j["frames"] = e.frames;
  j["bone_length_spread_ratio"] = finite(e.bone_length_spread_ratio);
  j["mean_bone_spread"] = e.stats.mean_bone_spread;
  j["bone_length_spread"] = e.stats.raw_bone_spread;
  j["bone_off_fraction"] = e.bone_off_fraction;
  j["joint_off_fraction"] = opt(e.joint_off_fraction);
  j["speed_ratio"] = finite(e.speed_ratio);
  j["acceleration_ratio"] = finite(e.acceleration_ratio);
  j["jerk_ratio"] = finite(e.jerk_ratio);
  j["mean_speed"] = e.stats.mean_speed;
  j["mean_acceleration"] = e.stats.mean_acceleration;
  j["mean_jerk"] = e.stats.mean_jerk;
  j["stagnation"] = e.stagnation;
  j["distance_to_source"] = opt(e.distance_to_source);
  j["diversity"] = opt(e.diversity);
  j["pose_diversity"] = opt(e.pose_diversity);
  j["fid_k"] = opt(e.fid_k);
  j["fid_k_baseline"] = opt(e.fid_k_baseline);
  j["fid_k_ratio"] = e.fid_k && e.fid_k_baseline && *e.fid_k_baseline > 0
                         ? nlohmann::json(*e.fid_k / *e.fid_k_baseline)
                         : nlohmann::json(nullptr);
  j["foot_skating"] = opt(e.foot_skating);
  j["foot_skating_ratio"] = opt(e.foot_skating_ratio);
  j["foot_skating_reference"] = opt(e.foot_skating_reference);
  j["pfc"] = opt(e.pfc);
  j["pfc_reference"] = opt(e.pfc_reference);
  auto finite_opt = [](const std::optional<double>& v) {
    return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  j["pfc_ratio"] = finite_opt(e.pfc_ratio);
  return j;
}

}  // namespace choreo

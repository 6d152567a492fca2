#include "preprocess/body.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <queue>

#include "motion/error.h"

namespace choreo {

namespace {

double distance(const float* frame, int a, int b) {
  double s = 0;
  for (int k = 0; k < 3; ++k) {
    const double d = double(frame[3 * b + k]) - frame[3 * a + k];
    s += d * d;
  }
  return std::sqrt(s);
}

// Candidate bones as undirected point pairs.
std::vector<std::pair<int, int>> candidate_bones(const Motion& like) {
  std::vector<std::pair<int, int>> out;
  if (like.skeleton) {
    const auto& parents = like.skeleton->parents;
    for (int i = 0; i < int(parents.size()); ++i)
      if (parents[i] >= 0) out.emplace_back(parents[i], i);
    return out;
  }
  for (const Edge& e : like.edges)
    if (e.from.size() == 1 && e.to.size() == 1 && e.from[0] != e.to[0])
      out.emplace_back(e.from[0], e.to[0]);
  return out;
}

double quantile(std::vector<double> v, double q) {
  const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}

using Vec = std::array<double, 3>;

double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
// a / |a|; false (a unchanged) when a has no length.
bool normalise(Vec& a) {
  const double n = std::sqrt(dot(a, a));
  if (n < 1e-12) return false;
  for (double& x : a) x /= n;
  return true;
}
Vec direction(const float* frame, int from, int to) {
  Vec d;
  for (int k = 0; k < 3; ++k) d[size_t(k)] = double(frame[3 * to + k]) - frame[3 * from + k];
  return d;
}
double angle(const Vec& unit_a, const Vec& unit_b) {
  return std::acos(std::clamp(dot(unit_a, unit_b), -1.0, 1.0));
}
// v turned by `radians` about the unit axis n (Rodrigues).
Vec turned(const Vec& v, const Vec& n, double radians) {
  const double c = std::cos(radians), s = std::sin(radians), d = dot(n, v);
  const Vec x = cross(n, v);
  Vec out;
  for (size_t k = 0; k < 3; ++k) out[k] = v[k] * c + x[k] * s + n[k] * d * (1 - c);
  return out;
}

// The index of the bone whose child is bones[bone].parent, or -1.
int parent_bone(const BodyModel& body, int bone) {
  for (int j = 0; j < bone; ++j)
    if (body.bones[size_t(j)].child == body.bones[size_t(bone)].parent) return j;
  return -1;
}

// The unit vector a bend measures from, at bones[bend.bone].parent: to the far end of the parent
// bone, or straight down; false when it has no length.
bool bend_reference(const BodyModel& body, const BodyBend& bend, const float* frame, Vec& u) {
  const int at = body.bones[size_t(bend.bone)].parent;
  if (bend.other >= 0) {
    u = direction(frame, at, body.bones[size_t(bend.other)].parent);
  } else {
    u = {0, 0, 0};
    u[size_t(body.up)] = -1;
  }
  return normalise(u);
}

// The range a projected bend may take: [low, high] widened by kBendMargin, open near the poles.
std::pair<double, double> allowed(const BodyBend& bend) {
  double low = bend.low - kBendMargin, high = bend.high + kBendMargin;
  if (low < kBendPole) low = 0;
  if (high > M_PI - kBendPole) high = M_PI;
  return {low, high};
}

// The rotation (row-major 3x3) that best turns the unit vectors `from` onto `to` in the least
// squares sense: Horn's quaternion method (J. Opt. Soc. Am. A 4, 1987), the eigenvector of the
// largest eigenvalue of a symmetric 4x4 matrix, found by Jacobi rotations.
std::array<double, 9> best_rotation(const std::vector<Vec>& from, const std::vector<Vec>& to,
                                    const std::vector<double>& weight) {
  double S[3][3] = {};
  for (size_t i = 0; i < from.size(); ++i)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) S[a][b] += weight[i] * from[i][size_t(a)] * to[i][size_t(b)];
  double N[4][4] = {
      {S[0][0] + S[1][1] + S[2][2], S[1][2] - S[2][1], S[2][0] - S[0][2], S[0][1] - S[1][0]},
      {S[1][2] - S[2][1], S[0][0] - S[1][1] - S[2][2], S[0][1] + S[1][0], S[2][0] + S[0][2]},
      {S[2][0] - S[0][2], S[0][1] + S[1][0], -S[0][0] + S[1][1] - S[2][2], S[1][2] + S[2][1]},
      {S[0][1] - S[1][0], S[2][0] + S[0][2], S[1][2] + S[2][1], -S[0][0] - S[1][1] + S[2][2]}};
  double V[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  for (int sweep = 0; sweep < 20; ++sweep) {
    double off = 0;
    for (int p = 0; p < 4; ++p)
      for (int q = p + 1; q < 4; ++q) off += N[p][q] * N[p][q];
    if (off < 1e-24) break;
    for (int p = 0; p < 4; ++p)
      for (int q = p + 1; q < 4; ++q) {
        if (std::abs(N[p][q]) < 1e-300) continue;
        const double theta = (N[q][q] - N[p][p]) / (2 * N[p][q]);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 4; ++k) {  // N <- N J (columns p, q)
          const double a = N[k][p], b = N[k][q];
          N[k][p] = c * a - s * b, N[k][q] = s * a + c * b;
        }
        for (int k = 0; k < 4; ++k) {  // N <- J^T N (rows p, q)
          const double a = N[p][k], b = N[q][k];
          N[p][k] = c * a - s * b, N[q][k] = s * a + c * b;
        }
        for (int k = 0; k < 4; ++k) {
          const double a = V[k][p], b = V[k][q];
          V[k][p] = c * a - s * b, V[k][q] = s * a + c * b;
        }
      }
  }
  int best = 0;
  for (int k = 1; k < 4; ++k)
    if (N[k][k] > N[best][best]) best = k;
  double w = V[0][best], x = V[1][best], y = V[2][best], z = V[3][best];
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  w /= n, x /= n, y /= n, z /= n;
  return {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
          2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
          2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
}

Vec rotate(const std::array<double, 9>& R, const std::array<float, 3>& v) {
  return {R[0] * v[0] + R[1] * v[1] + R[2] * v[2], R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
          R[6] * v[0] + R[7] * v[1] + R[8] * v[2]};
}

// The star's bones fitted to the directions `d` (indexed by bone), in place. The bones of a star
// that reaches further out than its point weigh their lengths squared, a fit of where they end
// rather than of where they point: a network's error is about the same in position for every
// point, so the direction of a short offset on such a star (CMU's collar-to-shoulder and
// buttock-to-thigh) is the noisiest, and weighed alike it shook the pelvis and chest and every
// limb on them (salsa fid_k 2.6-7.3x real at training seeds 1-3, against 2.0-3.6x weighted).
// The bones of a star at one point weigh alike: on Bandai-Namco's hips (a spine 2.3 times the
// length of the leg offsets) the weighted fit trembled (seed 1 jerk 1.8 -> 2.4x real, fid_k
// 0.35 -> 3.7x; docs/benchmarks.md, "Rigid offsets").
void fit_star(const BodyModel& body, const BodyStar& star, std::vector<Vec>& d) {
  bool reaches_out = false;
  for (int b : star.bones) reaches_out = reaches_out || body.bones[size_t(b)].parent != star.point;
  std::vector<Vec> from, to;
  std::vector<double> weight;
  for (size_t i = 0; i < star.bones.size(); ++i) {
    from.push_back({star.rest[i][0], star.rest[i][1], star.rest[i][2]});
    to.push_back(d[size_t(star.bones[i])]);
    const double length = body.bones[size_t(star.bones[i])].length;
    weight.push_back(reaches_out ? length * length : 1.0);
  }
  const std::array<double, 9> R = best_rotation(from, to, weight);
  for (size_t i = 0; i < star.bones.size(); ++i) d[size_t(star.bones[i])] = rotate(R, star.rest[i]);
}

std::vector<BodyBend> fit_bends(const BodyModel& body, const float* frames, long long rows, int D,
                                long long step, double q) {
  std::vector<BodyBend> bends;
  for (int i = 0; i < int(body.bones.size()); ++i) {
    BodyBend bend{i, parent_bone(body, i), 0, 0};
    if (bend.other < 0 && body.up < 0) continue;
    std::vector<double> angles;
    for (long long r = 0; r < rows; r += step) {
      const float* frame = frames + r * D;
      Vec u, d = direction(frame, body.bones[size_t(i)].parent, body.bones[size_t(i)].child);
      if (bend_reference(body, bend, frame, u) && normalise(d)) angles.push_back(angle(u, d));
    }
    if (angles.empty()) continue;
    bend.low = float(quantile(angles, q));
    bend.high = float(quantile(angles, 1.0 - q));
    bends.push_back(bend);
  }
  return bends;
}

// The spread (q .. 1-q quantiles) of the angle between the directions of bones a and b over the
// training frames; infinite when no frame gives both a length.
double angle_spread(const BodyModel& body, const float* frames, long long rows, int D,
                    long long step, double q, int a, int b) {
  const BodyBone &x = body.bones[size_t(a)], &y = body.bones[size_t(b)];
  std::vector<double> angles;
  for (long long r = 0; r < rows; r += step) {
    Vec u = direction(frames + r * D, x.parent, x.child);
    Vec v = direction(frames + r * D, y.parent, y.child);
    if (normalise(u) && normalise(v)) angles.push_back(angle(u, v));
  }
  return angles.empty() ? INFINITY : quantile(angles, 1.0 - q) - quantile(angles, q);
}

// Bones that leave one point (contiguous in the walk) and keep their angles to each other
// within 3 degrees over the training frames (the largest such set); then, one generation
// further out at a time, every bone leaving the far end of a member that keeps its angles to
// the members within 3 degrees too (salsa's collar-to-shoulder offsets on the chest, the hip
// joints on the pelvis): left to its bend alone, such a bone keeps its angle to its parent but
// swings round it, and with it the whole arm or leg.
std::vector<BodyStar> fit_stars(const BodyModel& body, const float* frames, long long rows, int D,
                                long long step, double q) {
  constexpr double kRigid = 3.0 * M_PI / 180;
  std::vector<BodyStar> stars;
  const int B = int(body.bones.size());
  std::vector<char> taken(size_t(B), 0);  // a member of an earlier star
  for (int first = 0; first < B;) {
    int end = first + 1;
    while (end < B && body.bones[size_t(end)].parent == body.bones[size_t(first)].parent) ++end;
    const int point = body.bones[size_t(first)].parent;
    std::vector<int> free;
    for (int i = first; i < end; ++i)
      if (!taken[size_t(i)]) free.push_back(i);
    // The largest set of them rigid to each other (greedy from each start): the pelvis even
    // where a marker on a loose strap leaves the same point.
    const auto rigid_pair = [&](int a, int b) {
      return angle_spread(body, frames, rows, D, step, q, a, b) < kRigid;
    };
    std::vector<int> members;
    for (size_t s = 0; s < free.size(); ++s) {
      std::vector<int> set = {free[s]};
      for (size_t t = s + 1; t < free.size(); ++t)
        if (std::all_of(set.begin(), set.end(), [&](int m) { return rigid_pair(m, free[t]); }))
          set.push_back(free[t]);
      if (set.size() > members.size()) members = std::move(set);
    }
    if (members.size() >= 2) {
      for (size_t m = 0; m < members.size(); ++m)  // grows while it is walked
        for (int c = members[m] + 1; c < B; ++c) {
          const bool further_out = body.bones[size_t(c)].parent == body.bones[size_t(members[m])].child;
          if (taken[size_t(c)] || !further_out) continue;
          bool fixed = true;
          for (size_t k = 0; fixed && k < members.size(); ++k)
            fixed = angle_spread(body, frames, rows, D, step, q, c, members[k]) < kRigid;
          if (fixed) members.push_back(c);
        }
      std::sort(members.begin(), members.end());
      // The rest directions: the first sampled frame where every bone of the star has a length.
      for (long long r = 0; r < rows; r += step) {
        BodyStar star{point, {}, {}};
        for (int i : members) {
          const BodyBone& b = body.bones[size_t(i)];
          Vec d = direction(frames + r * D, b.parent, b.child);
          if (!normalise(d)) break;
          star.bones.push_back(i);
          star.rest.push_back({float(d[0]), float(d[1]), float(d[2])});
        }
        if (star.bones.size() == members.size()) {
          for (int i : members) taken[size_t(i)] = 1;
          stars.push_back(std::move(star));
          break;
        }
      }
    }
    first = end;
  }
  return stars;
}

}  // namespace

BodyModel fit_body(const float* frames, long long rows, const Motion& like,
                   const std::vector<int>& static_points, int up, double max_spread,
                   double joint_quantile) {
  BodyModel body;
  if (rows < 2) return body;
  const int P = like.points, D = 3 * P;
  std::vector<char> is_static(static_cast<size_t>(P), 0);
  for (int p : static_points)
    if (p >= 0 && p < P) is_static[size_t(p)] = 1;
  // At most ~4000 frames, evenly spaced: the median of a length needs no more.
  const long long step = std::max(1LL, rows / 4000);
  struct Kept { int a, b; float length; };
  std::vector<Kept> kept;
  for (auto [a, b] : candidate_bones(like)) {
    if (a < 0 || b < 0 || a >= P || b >= P || is_static[size_t(a)] || is_static[size_t(b)]) continue;
    std::vector<double> len;
    for (long long r = 0; r < rows; r += step) len.push_back(distance(frames + r * D, a, b));
    double mean = 0, sq = 0;
    for (double l : len) mean += l, sq += l * l;
    mean /= double(len.size());
    const double sd = std::sqrt(std::max(0.0, sq / double(len.size()) - mean * mean));
    if (mean <= 1e-9 || sd / mean > max_spread) continue;
    std::nth_element(len.begin(), len.begin() + len.size() / 2, len.end());
    kept.push_back({a, b, float(len[len.size() / 2])});
  }
  // A breadth-first walk over the kept bones from the lowest point index of each component: for
  // a skeleton (parents before children) that is its own root-first order.
  std::vector<std::vector<std::pair<int, float>>> adj(static_cast<size_t>(P));
  for (const Kept& k : kept) {
    adj[size_t(k.a)].push_back({k.b, k.length});
    adj[size_t(k.b)].push_back({k.a, k.length});
  }
  std::vector<char> seen(static_cast<size_t>(P), 0);
  for (int root = 0; root < P; ++root) {
    if (seen[size_t(root)] || adj[size_t(root)].empty()) continue;
    std::queue<int> q;
    q.push(root);
    seen[size_t(root)] = 1;
    while (!q.empty()) {
      const int u = q.front();
      q.pop();
      for (auto [v, length] : adj[size_t(u)]) {
        if (seen[size_t(v)]) continue;  // a loop of bones: the walk keeps a spanning tree
        seen[size_t(v)] = 1;
        body.bones.push_back({u, v, length});
        q.push(v);
      }
    }
  }
  body.up = up;
  body.bends = fit_bends(body, frames, rows, D, step, joint_quantile);
  body.stars = fit_stars(body, frames, rows, D, step, joint_quantile);
  return body;
}

void project_onto_body(const BodyModel& body, float* frame, bool limit_joints) {
  if (body.empty()) return;
  // Directions come from the frame as it came in; positions are rewritten root first.
  thread_local std::vector<float> original;
  thread_local std::vector<Vec> d;
  thread_local std::vector<char> fitted;  // a bone further out whose star already set it
  int max_point = 0;
  for (const BodyBone& b : body.bones) max_point = std::max({max_point, b.parent, b.child});
  original.assign(frame, frame + 3 * (max_point + 1));
  const int B = int(body.bones.size());
  d.resize(size_t(B));
  fitted.assign(size_t(B), 0);
  const auto original_direction = [&](int i) {
    const BodyBone& b = body.bones[size_t(i)];
    d[size_t(i)] = direction(original.data(), b.parent, b.child);
    if (!normalise(d[size_t(i)])) d[size_t(i)] = {1, 0, 0};
  };
  size_t bend = 0, star = 0;  // both sorted by bone: walked along with the bones
  // The bones leaving one point are contiguous in the walk: one group at a time.
  for (int first = 0; first < B;) {
    const int point = body.bones[size_t(first)].parent;
    int end = first + 1;
    while (end < B && body.bones[size_t(end)].parent == point) ++end;
    for (int i = first; i < end; ++i)
      if (!fitted[size_t(i)]) original_direction(i);
    // The star whose first bone leaves this point, if any (its bones further out come later).
    const BodyStar* here =
        star < body.stars.size() && body.stars[star].bones.front() < end ? &body.stars[star] : nullptr;
    if (limit_joints && here) {
      for (int i : here->bones)
        if (i >= end) original_direction(i);
      fit_star(body, *here, d);
    }
    const size_t first_bend = bend;
    while (bend < body.bends.size() && body.bends[bend].bone < end) ++bend;
    // A star turns as a whole, so turning it into one bend's range can push another out: go
    // round again, six rounds at most (where its ranges cannot all hold at once, the last turn
    // wins). A bone on its own needs one turn.
    for (int round = 0; limit_joints && round < (here ? 6 : 1); ++round) {
      bool inside = true;
      for (size_t j = first_bend; j < bend; ++j) {
        const BodyBend& limit = body.bends[j];
        if (fitted[size_t(limit.bone)]) continue;  // rigid on its star: turned with it
        Vec u;
        if (!bend_reference(body, limit, frame, u)) continue;
        Vec& v = d[size_t(limit.bone)];
        const double now = angle(u, v);
        const auto [low, high] = allowed(limit);
        const double to = std::clamp(now, low, high);
        if (to == now) continue;
        inside = false;
        Vec axis = cross(u, v);
        if (!normalise(axis)) {  // along u: any axis across it
          axis = cross(u, std::abs(u[0]) < 0.9 ? Vec{1, 0, 0} : Vec{0, 1, 0});
          normalise(axis);
        }
        const bool in_star =
            here && std::binary_search(here->bones.begin(), here->bones.end(), limit.bone);
        if (in_star)
          for (int i : here->bones) d[size_t(i)] = turned(d[size_t(i)], axis, to - now);
        else
          v = turned(v, axis, to - now);
      }
      if (inside) break;
    }
    if (here) {
      if (limit_joints)
        for (int i : here->bones)
          if (i >= end) fitted[size_t(i)] = 1;
      ++star;
    }
    for (int i = first; i < end; ++i) {
      const BodyBone& b = body.bones[size_t(i)];
      for (int k = 0; k < 3; ++k)
        frame[3 * b.child + k] = float(frame[3 * point + k] + b.length * d[size_t(i)][size_t(k)]);
    }
    first = end;
  }
}

double body_length_error(const BodyModel& body, const float* frame) {
  double worst = 0;
  for (const BodyBone& b : body.bones)
    worst = std::max(worst, std::abs(distance(frame, b.parent, b.child) / b.length - 1.0));
  return worst;
}

double body_joint_error(const BodyModel& body, const float* frame) {
  double worst = 0;
  for (const BodyBend& bend : body.bends) {
    const BodyBone& b = body.bones[size_t(bend.bone)];
    Vec u, v = direction(frame, b.parent, b.child);
    if (!bend_reference(body, bend, frame, u) || !normalise(v)) continue;
    const double now = angle(u, v);
    const auto [low, high] = allowed(bend);
    worst = std::max({worst, low - now, now - high});
  }
  return worst;
}

double body_star_error(const BodyModel& body, const float* frame) {
  double worst = 0;
  std::vector<Vec> d(body.bones.size());
  for (const BodyStar& star : body.stars) {
    for (int i : star.bones) {
      d[size_t(i)] = direction(frame, body.bones[size_t(i)].parent, body.bones[size_t(i)].child);
      normalise(d[size_t(i)]);
    }
    std::vector<Vec> fitted = d;
    fit_star(body, star, fitted);
    for (int i : star.bones) worst = std::max(worst, angle(d[size_t(i)], fitted[size_t(i)]));
  }
  return worst;
}

nlohmann::json BodyModel::to_json() const {
  nlohmann::json j = nlohmann::json::array();
  for (const BodyBone& b : bones) j.push_back({b.parent, b.child, b.length});
  return j;
}

nlohmann::json BodyModel::joints_to_json() const {
  nlohmann::json j;
  j["up"] = up;
  j["bends"] = nlohmann::json::array();
  for (const BodyBend& x : bends) j["bends"].push_back({x.bone, x.other, x.low, x.high});
  j["stars"] = nlohmann::json::array();
  for (const BodyStar& x : stars) j["stars"].push_back({x.point, x.bones, x.rest});
  return j;
}

void BodyModel::read_joints(const nlohmann::json& j) {
  up = -1;
  bends.clear();
  stars.clear();
  if (j.is_null()) return;
  const auto bad = [](const std::string& what) { throw_bad_input("model", "joints: " + what); };
  if (!j.is_object() || !j.contains("up") || !j["up"].is_number_integer() || !j.contains("bends") ||
      !j["bends"].is_array() || !j.contains("stars") || !j["stars"].is_array())
    bad("expected {\"up\": -1..2, \"bends\": [...], \"stars\": [...]}");
  up = j["up"].get<int>();
  if (up < -1 || up > 2) bad(fmt::format("up {}: expected -1, 0, 1 or 2", up));
  const int B = int(bones.size());
  for (const auto& x : j["bends"]) {
    const bool shaped = x.is_array() && x.size() == 4 && x[0].is_number_integer() &&
                        x[1].is_number_integer() && x[2].is_number() && x[3].is_number();
    const int bone = shaped ? x[0].get<int>() : -1, other = shaped ? x[1].get<int>() : -2;
    const double low = shaped ? x[2].get<double>() : 0, high = shaped ? x[3].get<double>() : 0;
    const bool fits = shaped && bone >= 0 && bone < B && (bends.empty() || bends.back().bone < bone) &&
                      other == parent_bone(*this, bone) && (other >= 0 || up >= 0) && low >= 0 &&
                      low <= high && high <= M_PI + 1e-6;
    if (!fits)
      bad(fmt::format("bad bend {}: expected [bone, its parent bone (or -1 with an up axis), 0 <= "
                      "low <= high <= pi] over {} bones, sorted by bone", x.dump(), B));
    bends.push_back({bone, other, float(low), float(high)});
  }
  // A star's bones leave its point, or the far end of one of its earlier bones.
  const auto leaves_star = [&](const BodyStar& star, int from) {
    if (from == star.point) return true;
    for (int m : star.bones)
      if (bones[size_t(m)].child == from) return true;
    return false;
  };
  for (const auto& x : j["stars"]) {
    BodyStar star;
    bool fits = x.is_array() && x.size() == 3 && x[0].is_number_integer() && x[1].is_array() &&
                x[2].is_array() && x[1].size() >= 2 && x[1].size() == x[2].size();
    if (fits) star.point = x[0].get<int>();
    for (size_t i = 0; fits && i < x[1].size(); ++i) {
      const auto& b = x[1][i];
      const auto& r = x[2][i];
      fits = b.is_number_integer() && b.get<int>() >= 0 && b.get<int>() < B &&
             leaves_star(star, bones[size_t(b.get<int>())].parent) &&
             (star.bones.empty() || star.bones.back() < b.get<int>()) && r.is_array() &&
             r.size() == 3 && r[0].is_number() && r[1].is_number() && r[2].is_number();
      if (!fits) break;
      Vec v = {r[0].get<double>(), r[1].get<double>(), r[2].get<double>()};
      fits = normalise(v);
      star.bones.push_back(b.get<int>());
      star.rest.push_back({float(v[0]), float(v[1]), float(v[2])});
    }
    fits = fits && (stars.empty() || stars.back().bones.front() < star.bones.front());
    if (!fits)
      bad(fmt::format("bad star {}: expected [point, [2 or more bones leaving it, then bones "
                      "leaving their far ends, ascending], "
                      "[a direction [x, y, z] per bone]] over {} bones, sorted by first bone",
                      x.dump(), B));
    stars.push_back(std::move(star));
  }
}

BodyModel BodyModel::from_json(const nlohmann::json& j, int points) {
  BodyModel body;
  if (j.is_null()) return body;
  if (!j.is_array()) throw_bad_input("model", "body: expected an array of [parent, child, length]");
  for (const auto& b : j) {
    if (!b.is_array() || b.size() != 3 || !b[0].is_number_integer() || !b[1].is_number_integer() ||
        !b[2].is_number() || b[2].get<double>() <= 0 || b[0].get<int>() < 0 ||
        b[0].get<int>() >= points || b[1].get<int>() < 0 || b[1].get<int>() >= points)
      throw_bad_input("model", fmt::format("body: bad bone {}: expected [parent, child, length > 0] with points below {}",
                                           b.dump(), points));
    body.bones.push_back({b[0].get<int>(), b[1].get<int>(), b[2].get<float>()});
  }
  return body;
}

}  // namespace choreo

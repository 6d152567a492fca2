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

}  // namespace

BodyModel fit_body(const float* frames, long long rows, const Motion& like,
                   const std::vector<int>& static_points, double max_spread) {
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
  return body;
}

void project_onto_body(const BodyModel& body, float* frame) {
  if (body.empty()) return;
  // Directions come from the frame as it came in; positions are rewritten root first.
  thread_local std::vector<float> original;
  int max_point = 0;
  for (const BodyBone& b : body.bones) max_point = std::max({max_point, b.parent, b.child});
  original.assign(frame, frame + 3 * (max_point + 1));
  for (const BodyBone& b : body.bones) {
    double d[3], n = 0;
    for (int k = 0; k < 3; ++k) {
      d[k] = double(original[size_t(3 * b.child + k)]) - original[size_t(3 * b.parent + k)];
      n += d[k] * d[k];
    }
    n = std::sqrt(n);
    if (n < 1e-12) d[0] = 1, d[1] = d[2] = 0, n = 1;
    for (int k = 0; k < 3; ++k)
      frame[3 * b.child + k] = float(frame[3 * b.parent + k] + b.length * d[k] / n);
  }
}

double body_length_error(const BodyModel& body, const float* frame) {
  double worst = 0;
  for (const BodyBone& b : body.bones)
    worst = std::max(worst, std::abs(distance(frame, b.parent, b.child) / b.length - 1.0));
  return worst;
}

nlohmann::json BodyModel::to_json() const {
  nlohmann::json j = nlohmann::json::array();
  for (const BodyBone& b : bones) j.push_back({b.parent, b.child, b.length});
  return j;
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

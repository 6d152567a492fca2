#include "edit/stitch.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include "preprocess/axes.h"
#include "preprocess/facing.h"

namespace choreo {

namespace {

// A bone is one whose length stays within kRigidSpread of itself over kRigidWindow frames either
// side of a gap: a rig's bones and markers on one limb segment, not Bandai-Namco's joint_Root
// (fixed at the origin while the hips travel away from it) or markers across a bending joint.
constexpr int kRigidWindow = 30;
constexpr float kRigidSpread = 0.05f;

double smoothstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3 - 2 * u);
}

// An offset whose slope is 1 at t = 0 and which is gone, slope and all, by t = tau.
double fading_ramp(double t, double tau) {
  if (t <= 0 || t >= tau) return 0;
  const double r = 1 - t / tau;
  return t * r * r;
}

std::vector<int> all_points(const Motion& m, const std::vector<int>& points) {
  if (!points.empty()) return points;
  std::vector<int> all(size_t(m.points));
  for (int i = 0; i < m.points; ++i) all[size_t(i)] = i;
  return all;
}

std::vector<bool> as_mask(int points, const std::vector<int>& selected) {
  std::vector<bool> mask(size_t(points), selected.empty());
  for (int p : selected) mask[size_t(p)] = true;
  return mask;
}

double distance(const float* a, const float* b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// Puts `child` at `length` from `parent` along its current direction; returns the move.
Vec3 set_length(const float* parent, float* child, float length) {
  double d[3] = {child[0] - parent[0], child[1] - parent[1], child[2] - parent[2]};
  const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  Vec3 move{0, 0, 0};
  if (n < 1e-12) return move;
  for (int c = 0; c < 3; ++c) {
    const float to = float(parent[c] + d[c] / n * length);
    move[size_t(c)] = to - child[c];
    child[c] = to;
  }
  return move;
}

// The take's facing per frame, when it names its left and right; empty otherwise.
std::vector<float> yaws_of(const Motion& m) {
  const FacingGroups g = find_facing_groups(m);
  if (!g.found()) return {};
  return facing_yaws(m, g.left, g.right);
}

Vec3 centre_of(const Motion& m, int frame) {
  const auto [a, b] = horizontal_axes(m.up);
  double s0 = 0, s1 = 0;
  for (int p = 0; p < m.points; ++p) s0 += m.at(frame, p)[a], s1 += m.at(frame, p)[b];
  Vec3 c{0, 0, 0};
  c[size_t(a)] = float(s0 / std::max(1, m.points));
  c[size_t(b)] = float(s1 / std::max(1, m.points));
  return c;
}

bool is_descendant(const std::vector<int>& parents, int point, int of) {
  for (int a = point; a >= 0; a = parents[size_t(a)])
    if (a == of) return true;
  return false;
}

// Every point after its parent: a skeleton's own order, but a tree walked through a marker
// figure's edges (bone_parents) may give a point a parent with a higher index.
std::vector<int> root_first(const std::vector<int>& parents) {
  std::vector<int> depth(parents.size(), 0), order(parents.size());
  for (size_t p = 0; p < parents.size(); ++p)
    for (int a = parents[p]; a >= 0; a = parents[size_t(a)]) ++depth[p];
  for (size_t p = 0; p < order.size(); ++p) order[p] = int(p);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return depth[size_t(a)] < depth[size_t(b)]; });
  return order;
}

}  // namespace

std::vector<int> bone_parents(const Motion& take) {
  if (take.skeleton && int(take.skeleton->parents.size()) == take.points) return take.skeleton->parents;
  std::vector<int> parents(size_t(take.points), -1);
  std::vector<std::vector<int>> next(size_t(take.points));
  for (const Edge& e : take.edges)
    if (e.from.size() == 1 && e.to.size() == 1 && e.from[0] != e.to[0] && e.from[0] >= 0 &&
        e.to[0] >= 0 && e.from[0] < take.points && e.to[0] < take.points) {
      next[size_t(e.from[0])].push_back(e.to[0]);
      next[size_t(e.to[0])].push_back(e.from[0]);
    }
  std::vector<bool> seen(size_t(take.points), false);
  for (int root = 0; root < take.points; ++root) {
    if (seen[size_t(root)]) continue;
    std::deque<int> queue{root};
    seen[size_t(root)] = true;
    while (!queue.empty()) {
      const int p = queue.front();
      queue.pop_front();
      for (int q : next[size_t(p)])
        if (!seen[size_t(q)]) seen[size_t(q)] = true, parents[size_t(q)] = p, queue.push_back(q);
    }
  }
  return parents;
}

std::vector<float> bone_lengths(const Motion& take, const std::vector<int>& parents, int frame) {
  std::vector<float> out(size_t(take.points), 0.0f);
  for (int p = 0; p < take.points; ++p)
    if (parents[size_t(p)] >= 0) out[size_t(p)] = float(distance(take.at(frame, p), take.at(frame, parents[size_t(p)])));
  return out;
}

std::vector<float> edge_lengths(const Motion& take, const std::vector<int>& parents, const Gap& gap) {
  // The frames either side of the gap (up to kRigidWindow each) say which bones are bones.
  std::vector<int> frames;
  for (int t = std::max(0, gap.start - kRigidWindow); t < gap.start; ++t) frames.push_back(t);
  for (int t = gap.end; t < std::min(take.frames, gap.end + kRigidWindow); ++t) frames.push_back(t);
  std::vector<float> out(size_t(take.points), 0.0f);
  if (frames.empty()) return out;
  std::vector<float> low(size_t(take.points), 1e30f), high(size_t(take.points), 0.0f);
  for (int f : frames) {
    const std::vector<float> l = bone_lengths(take, parents, f);
    for (size_t i = 0; i < l.size(); ++i) low[i] = std::min(low[i], l[i]), high[i] = std::max(high[i], l[i]);
  }
  // The length at the edges themselves (their mean), for a bone that keeps it around the gap.
  std::vector<int> edges;
  if (gap.start > 0) edges.push_back(gap.start - 1);
  if (gap.end < take.frames) edges.push_back(gap.end);
  for (int f : edges) {
    const std::vector<float> l = bone_lengths(take, parents, f);
    for (size_t i = 0; i < l.size(); ++i) out[i] += l[i] / float(edges.size());
  }
  for (size_t i = 0; i < out.size(); ++i)
    if (high[i] - low[i] > kRigidSpread * out[i]) out[i] = 0.0f;
  return out;
}

void stitch_edges(Motion& out, const Motion& proposal, const Motion& source, const Gap& gap,
                  const std::vector<int>& points) {
  const int S = gap.start, E = gap.end, n = E - S;
  const bool has_start = S > 0, has_end = E < source.frames;
  // Proposal frame i stands for take frame S - 2 + i: the edges are frames 1 (S - 1) and n + 2
  // (E), and each edge's velocity is measured the same way on both sides, away from the gap.
  const int first = 1, last = n + 2;
  const double span = n + 1, tau = std::max(1.0, span / 2);
  for (int p : all_points(out, points))
    for (int c = 0; c < 3; ++c) {
      double r0 = 0, v0 = 0, r1 = 0, v1 = 0;
      if (has_start) {
        r0 = source.at(S - 1, p)[c] - proposal.at(first, p)[c];
        if (S >= 2)
          v0 = (source.at(S - 1, p)[c] - source.at(S - 2, p)[c]) -
               (proposal.at(first, p)[c] - proposal.at(first - 1, p)[c]);
      }
      if (has_end) {
        r1 = source.at(E, p)[c] - proposal.at(last, p)[c];
        if (E + 1 < source.frames)
          v1 = (source.at(E + 1, p)[c] - source.at(E, p)[c]) -
               (proposal.at(last + 1, p)[c] - proposal.at(last, p)[c]);
      }
      if (!has_start) r0 = r1;  // an open edge: the other edge's offset throughout
      if (!has_end) r1 = r0;
      for (int t = S; t < E; ++t) {
        const double i = t - (S - 1);  // 1 .. n
        const double offset = r0 + (r1 - r0) * smoothstep(i / span) + v0 * fading_ramp(i, tau) -
                              v1 * fading_ramp(span - i, tau);
        out.at(t, p)[c] = float(proposal.at(int(i) + first, p)[c] + offset);
      }
    }
}

void keep_lengths(Motion& out, const Gap& gap, const std::vector<int>& parents,
                  const std::vector<float>& lengths, const std::vector<int>& points) {
  const std::vector<bool> chosen = as_mask(out.points, points);
  const std::vector<int> order = root_first(parents);
  for (int t = gap.start; t < gap.end; ++t)
    for (int p : order) {
      const int q = parents[size_t(p)];
      if (q < 0 || !chosen[size_t(p)] || lengths[size_t(p)] <= 0) continue;
      const Vec3 move = set_length(out.at(t, q), out.at(t, p), lengths[size_t(p)]);
      // The subtree below p moves with it, so that bones further out keep their directions
      // (only points being made: the others are kept as they are).
      for (int d = 0; d < out.points; ++d)
        if (d != p && chosen[size_t(d)] && is_descendant(parents, d, p))
          for (int c = 0; c < 3; ++c) out.at(t, d)[c] += move[size_t(c)];
    }
}

Motion attach_region(const Motion& made, const Motion& source, int first, const std::vector<int>& region) {
  const std::vector<int> parents = bone_parents(source);
  const std::vector<bool> in = as_mask(source.points, region);
  const std::vector<float> yaw_source = yaws_of(source), yaw_made = yaws_of(made);
  const bool turn = !yaw_source.empty() && !yaw_made.empty();
  const auto [a, b] = rotation_plane(source.up);
  Motion out = made;
  out.names = source.names;
  out.skeleton = source.skeleton;
  out.edges = source.edges;
  out.valid.clear();
  for (int m = 0; m < made.frames; ++m) {
    const int t = std::clamp(first + m, 0, source.frames - 1);
    for (int p = 0; p < out.points; ++p) std::copy_n(source.at(t, p), 3, out.at(m, p));
    const double dyaw = turn ? yaw_source[size_t(t)] - yaw_made[size_t(m)] : 0.0;
    const double cs = std::cos(dyaw), sn = std::sin(dyaw);
    for (int p = 0; p < out.points; ++p) {
      if (!in[size_t(p)]) continue;
      const int q = parents[size_t(p)];
      if (q >= 0 && in[size_t(q)]) continue;  // placed with its region's root below
      // p is where the region meets the body (or a root): its subtree inside the region, turned
      // about the vertical through the made body's parent point and hung from the source's.
      const float* anchor_made = q >= 0 ? made.at(m, q) : made.at(m, p);
      const float* anchor_source = q >= 0 ? source.at(t, q) : source.at(t, p);
      for (int d = 0; d < out.points; ++d) {
        if (!in[size_t(d)] || !is_descendant(parents, d, p)) continue;
        float rel[3] = {made.at(m, d)[0] - anchor_made[0], made.at(m, d)[1] - anchor_made[1],
                        made.at(m, d)[2] - anchor_made[2]};
        const double ra = rel[a], rb = rel[b];
        rel[a] = float(cs * ra - sn * rb);
        rel[b] = float(sn * ra + cs * rb);
        for (int c = 0; c < 3; ++c) out.at(m, d)[c] = anchor_source[c] + rel[c];
      }
    }
  }
  // The region's bones, from where it meets the body outward, as long as the source's.
  for (int m = 0; m < made.frames; ++m) {
    const int t = std::clamp(first + m, 0, source.frames - 1);
    keep_lengths(out, Gap{m, m + 1}, parents, bone_lengths(source, parents, t), region);
  }
  return out;
}

void follow_path(Motion& out, const Motion& source, const Gap& gap, const std::vector<PathPoint>& path) {
  const auto [a, b] = horizontal_axes(out.up);
  // Anchors (frame, h0, h1): the source's centre at the edges, the path's rows inside the gap.
  struct Anchor { double frame, h0, h1; };
  std::vector<Anchor> anchors;
  if (gap.start > 0) {
    const Vec3 c = centre_of(source, gap.start - 1);
    anchors.push_back({double(gap.start - 1), c[size_t(a)], c[size_t(b)]});
  }
  for (const PathPoint& p : path) {
    const double f = p.seconds * out.fps;
    if (f > gap.start - 1 && f < gap.end) anchors.push_back({f, p.h0, p.h1});
  }
  if (gap.end < source.frames) {
    const Vec3 c = centre_of(source, gap.end);
    anchors.push_back({double(gap.end), c[size_t(a)], c[size_t(b)]});
  }
  if (anchors.empty()) return;
  for (int t = gap.start; t < gap.end; ++t) {
    size_t k = 0;
    while (k + 1 < anchors.size() && anchors[k + 1].frame < t) ++k;
    const Anchor& lo = anchors[k];
    const Anchor& hi = anchors[std::min(k + 1, anchors.size() - 1)];
    const double u = hi.frame > lo.frame ? std::clamp((t - lo.frame) / (hi.frame - lo.frame), 0.0, 1.0) : 0.0;
    const double want0 = lo.h0 + (hi.h0 - lo.h0) * u, want1 = lo.h1 + (hi.h1 - lo.h1) * u;
    const Vec3 c = centre_of(out, t);
    for (int p = 0; p < out.points; ++p) {
      out.at(t, p)[a] += float(want0 - c[size_t(a)]);
      out.at(t, p)[b] += float(want1 - c[size_t(b)]);
    }
  }
}

void reach_key(Motion& out, const Gap& gap, const FillKey& key, const std::vector<int>& parents,
               const std::vector<FillKey>& others, const std::vector<int>& region) {
  if (key.point < 0 || !key.at) return;
  const std::vector<bool> movable = as_mask(out.points, region);
  // The chain: the key's point and up to three ancestors, the last of which stays put; with a
  // region, it ends at the first point outside it.
  std::vector<int> chain{key.point};
  while (chain.size() < 4 && parents[size_t(chain.back())] >= 0 && movable[size_t(chain.back())])
    chain.push_back(parents[size_t(chain.back())]);
  std::reverse(chain.begin(), chain.end());  // chain[0] fixed ... chain.back() = key.point
  // The bump's feet: the gap's edges, or the next key of the same point on either side.
  int lo = gap.start - 1, hi = gap.end;
  for (const FillKey& o : others)
    if ((o.point == key.point || o.point < 0) && o.frame != key.frame) {
      if (o.frame < key.frame) lo = std::max(lo, o.frame);
      if (o.frame > key.frame) hi = std::min(hi, o.frame);
    }
  const Vec3 at = *key.at;
  float delta[3];
  for (int c = 0; c < 3; ++c) delta[c] = at[size_t(c)] - out.at(key.frame, key.point)[c];
  for (int t = lo + 1; t < hi; ++t) {
    const double w = t <= key.frame ? smoothstep(double(t - lo) / (key.frame - lo))
                                    : smoothstep(double(hi - t) / (hi - key.frame));
    if (w <= 0) continue;
    float target[3];
    for (int c = 0; c < 3; ++c) target[c] = out.at(t, key.point)[c] + float(w) * delta[c];
    // FABRIK on the chain's positions at frame t.
    const size_t n = chain.size();
    std::vector<std::array<double, 3>> x(n);
    std::vector<double> len(n, 0.0);
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) x[i][size_t(c)] = out.at(t, chain[i])[c];
    for (size_t i = 1; i < n; ++i) len[i] = distance(out.at(t, chain[i]), out.at(t, chain[i - 1]));
    const std::array<double, 3> base = x[0];
    const std::array<double, 3> goal{target[0], target[1], target[2]};
    const auto pull = [](const std::array<double, 3>& from, std::array<double, 3>& p, double l) {
      double d[3], s = 0;
      for (int c = 0; c < 3; ++c) d[c] = p[size_t(c)] - from[size_t(c)], s += d[c] * d[c];
      s = std::sqrt(s);
      if (s < 1e-12) return;
      for (int c = 0; c < 3; ++c) p[size_t(c)] = from[size_t(c)] + d[c] / s * l;
    };
    for (int iter = 0; iter < 20 && n > 1; ++iter) {
      x[n - 1] = goal;
      for (size_t i = n - 1; i-- > 0;) pull(x[i + 1], x[i], len[i + 1]);
      x[0] = base;
      for (size_t i = 1; i < n; ++i) pull(x[i - 1], x[i], len[i]);
      double miss = 0;
      for (int c = 0; c < 3; ++c) miss += (x[n - 1][size_t(c)] - goal[size_t(c)]) * (x[n - 1][size_t(c)] - goal[size_t(c)]);
      if (miss < 1e-12) break;
    }
    if (n == 1) x[0] = goal;  // a root point moves freely, and the body with it
    // Out of the chain's reach (a marker figure's "bones" stretch, or a key too far away): the
    // key is met all the same, the shortfall shared along the chain rather than missed.
    if (n > 1) {
      std::array<double, 3> short_by;
      for (int c = 0; c < 3; ++c) short_by[size_t(c)] = goal[size_t(c)] - x[n - 1][size_t(c)];
      for (size_t i = 1; i < n; ++i)
        for (int c = 0; c < 3; ++c) x[i][size_t(c)] += short_by[size_t(c)] * double(i) / double(n - 1);
    }
    // Every point below the chain's first joint moves with the deepest chain joint above it.
    std::vector<std::array<float, 3>> move(n);
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) move[i][size_t(c)] = float(x[i][size_t(c)]) - out.at(t, chain[i])[c];
    const size_t first_moving = n == 1 ? 0 : 1;
    for (int d = 0; d < out.points; ++d)
      for (size_t i = n; i-- > first_moving && movable[size_t(d)];)
        if (is_descendant(parents, d, chain[i])) {
          for (int c = 0; c < 3; ++c) out.at(t, d)[c] += move[i][size_t(c)];
          break;
        }
  }
}

void interpolate_gap(Motion& out, const Gap& gap, Interpolation kind, const std::vector<int>& points) {
  const int S = gap.start, E = gap.end;
  const int from = S > 0 ? S - 1 : E, to = E < out.frames ? E : S - 1;
  for (int t = S; t < E; ++t) {
    double u = double(t - (S - 1)) / double(E - (S - 1));
    if (kind == Interpolation::Smooth) u = smoothstep(u);
    for (int p : all_points(out, points))
      for (int c = 0; c < 3; ++c)
        out.at(t, p)[c] = float(out.at(from, p)[c] + (out.at(to, p)[c] - out.at(from, p)[c]) * u);
  }
}

}  // namespace choreo

// Dynamic time warping by the textbook recurrence, with the back-pointers kept (see dtw.h).
#include "eval/dtw.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "motion/error.h"

namespace choreo {

namespace {

constexpr int64_t kMaxCells = 16'000'000;

float distance(const float* x, const float* y, int dims) {
  double s = 0;
  for (int d = 0; d < dims; ++d) {
    const double v = double(x[d]) - y[d];
    s += v * v;
  }
  return float(std::sqrt(s));
}

}  // namespace

DtwAlignment align_dtw(const std::vector<float>& a, int na, const std::vector<float>& b, int nb,
                       int dims) {
  if (na < 1 || nb < 1) throw_bad_argument("time warping needs two non-empty sequences");
  if (dims < 1) throw_bad_argument("time warping needs vectors of at least one dimension");
  if (int64_t(na) * nb > kMaxCells)
    throw_bad_argument("time warping " + std::to_string(na) + " frames against " +
                       std::to_string(nb) + " needs more than " + std::to_string(kMaxCells) +
                       " cells; compare shorter takes");
  if (a.size() < size_t(na) * dims || b.size() < size_t(nb) * dims)
    throw_bad_argument("time warping: a sequence holds fewer values than frames × dims");
  // cost(i, j): least total distance of an alignment of a[0..i] with b[0..j]; step(i, j): the
  // move that reached it (0 diagonal, 1 from above: i - 1, 2 from the left: j - 1).
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> cost(size_t(na) * nb, inf);
  std::vector<uint8_t> step(size_t(na) * nb, 0);
  auto at = [nb](int i, int j) { return size_t(i) * nb + j; };
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < nb; ++j) {
      const float d = distance(&a[size_t(i) * dims], &b[size_t(j) * dims], dims);
      if (i == 0 && j == 0) {
        cost[0] = d;
        continue;
      }
      float best = inf;
      uint8_t how = 0;
      if (i > 0 && j > 0 && cost[at(i - 1, j - 1)] < best) best = cost[at(i - 1, j - 1)], how = 0;
      if (i > 0 && cost[at(i - 1, j)] < best) best = cost[at(i - 1, j)], how = 1;
      if (j > 0 && cost[at(i, j - 1)] < best) best = cost[at(i, j - 1)], how = 2;
      cost[at(i, j)] = best + d;
      step[at(i, j)] = how;
    }
  DtwAlignment out;
  int i = na - 1, j = nb - 1;
  for (;;) {
    out.pairs.emplace_back(i, j);
    if (i == 0 && j == 0) break;
    const uint8_t how = step[at(i, j)];
    if (how == 0) --i, --j;
    else if (how == 1) --i;
    else --j;
  }
  std::reverse(out.pairs.begin(), out.pairs.end());
  for (const auto& [p, q] : out.pairs) {
    out.distance.push_back(distance(&a[size_t(p) * dims], &b[size_t(q) * dims], dims));
    out.total += out.distance.back();
  }
  return out;
}

std::vector<int> largest_differences(const DtwAlignment& alignment, int k, int min_gap) {
  std::vector<int> order(alignment.distance.size());
  for (size_t n = 0; n < order.size(); ++n) order[n] = int(n);
  std::sort(order.begin(), order.end(),
            [&](int x, int y) { return alignment.distance[x] > alignment.distance[y]; });
  std::vector<int> picked;
  for (int n : order) {
    if (int(picked.size()) >= k) break;
    if (std::all_of(picked.begin(), picked.end(), [&](int p) { return std::abs(p - n) >= min_gap; }))
      picked.push_back(n);
  }
  return picked;
}

}  // namespace choreo

#include "preprocess/placement.h"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "motion/error.h"
#include "preprocess/axes.h"

namespace choreo {

namespace {

std::vector<bool> moving_mask(int points, const std::vector<int>& fixed) {
  std::vector<bool> moves(size_t(points), true);
  for (int p : fixed)
    if (p >= 0 && p < points) moves[size_t(p)] = false;
  return moves;
}

float lowest(const float* frame, int points, int up, const std::vector<bool>& moves) {
  float low = 0;
  bool any = false;
  for (int p = 0; p < points; ++p)
    if (moves[size_t(p)]) low = any ? std::min(low, frame[3 * p + up]) : frame[3 * p + up], any = true;
  return low;
}

float percentile(std::vector<float> v, double q) {
  const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}

}  // namespace

Placement fit_placement(const float* frames, long long rows, int points,
                        const std::vector<int>& static_points, UpAxis up, bool centred) {
  Placement where;
  if (rows < 1 || points < 1) return where;
  where.points = points;
  where.up = up == UpAxis::Y ? 1 : 2;
  where.fixed = static_points;
  const std::vector<bool> moves = moving_mask(points, static_points);
  const auto [h0, h1] = horizontal_axes(up);
  std::vector<float> lows(static_cast<size_t>(rows));
  double c0 = 0, c1 = 0;
  int moving = 0;
  for (int p = 0; p < points; ++p) moving += moves[size_t(p)] ? 1 : 0;
  for (long long r = 0; r < rows; ++r) {
    const float* f = frames + size_t(r) * points * 3;
    lows[size_t(r)] = lowest(f, points, where.up, moves);
    for (int p = 0; p < points; ++p)
      if (moves[size_t(p)]) c0 += f[3 * p + h0], c1 += f[3 * p + h1];
  }
  where.floor_low = percentile(lows, 0.005);
  where.floor_high = percentile(lows, 0.995);
  if (centred && moving > 0)
    where.centre = std::pair<float, float>{float(c0 / (double(rows) * moving)),
                                           float(c1 / (double(rows) * moving))};
  return where;
}

void keep_in_place(const Placement& where, float* frame) {
  if (where.empty()) return;
  const std::vector<bool> moves = moving_mask(where.points, where.fixed);
  const float low = lowest(frame, where.points, where.up, moves);
  const float lift = std::clamp(low, where.floor_low, where.floor_high) - low;
  float d0 = 0, d1 = 0;
  const auto [h0, h1] = horizontal_axes(where.up == 1 ? UpAxis::Y : UpAxis::Z);
  if (where.centre) {
    double s0 = 0, s1 = 0;
    int n = 0;
    for (int p = 0; p < where.points; ++p)
      if (moves[size_t(p)]) s0 += frame[3 * p + h0], s1 += frame[3 * p + h1], ++n;
    if (n > 0) d0 = where.centre->first - float(s0 / n), d1 = where.centre->second - float(s1 / n);
  }
  for (int p = 0; p < where.points; ++p) {
    if (!moves[size_t(p)]) continue;
    frame[3 * p + where.up] += lift;
    frame[3 * p + h0] += d0;
    frame[3 * p + h1] += d1;
  }
}

nlohmann::json Placement::to_json() const {
  nlohmann::json j = {{"up", up}, {"floor", {floor_low, floor_high}}, {"fixed", fixed}};
  if (centre) j["centre"] = {centre->first, centre->second};
  return j;
}

Placement Placement::from_json(const nlohmann::json& j, int points_) {
  Placement where;
  if (j.is_null()) return where;
  auto bad = [&](const std::string& what) {
    throw_bad_input("model", fmt::format("placement: {}, got {}", what, j.dump()));
  };
  try {
    if (!j.is_object()) bad("expected an object {up, floor, fixed[, centre]}");
    where.up = j.at("up").get<int>();
    if (where.up != 1 && where.up != 2) bad("up must be 1 (Y) or 2 (Z)");
    const auto& fl = j.at("floor");
    if (!fl.is_array() || fl.size() != 2) bad("floor must be [low, high]");
    where.floor_low = fl[0].get<float>();
    where.floor_high = fl[1].get<float>();
    if (!(where.floor_low <= where.floor_high)) bad("floor must be [low, high] with low <= high");
    where.fixed = j.at("fixed").get<std::vector<int>>();
    for (int p : where.fixed)
      if (p < 0 || p >= points_) bad(fmt::format("fixed point {} outside [0, {})", p, points_));
    if (j.contains("centre")) {
      const auto& c = j.at("centre");
      if (!c.is_array() || c.size() != 2) bad("centre must be [h0, h1]");
      where.centre = std::pair<float, float>{c[0].get<float>(), c[1].get<float>()};
    }
  } catch (const nlohmann::json::exception&) {
    bad("expected {\"up\": 1|2, \"floor\": [low, high], \"fixed\": [points...]}");
  }
  where.points = points_;
  return where;
}

}  // namespace choreo

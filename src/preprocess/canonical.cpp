#include "preprocess/canonical.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "preprocess/axes.h"
#include "preprocess/facing.h"

namespace choreo {

std::vector<FrameTransform> center_frames(Motion& m) {
  const auto [h0, h1] = horizontal_axes(m.up);
  std::vector<FrameTransform> out(m.frames);
  for (int f = 0; f < m.frames; ++f) {
    double sum0 = 0, sum1 = 0;
    int n = 0;
    for (int p = 0; p < m.points; ++p)
      if (m.is_valid(f, p)) sum0 += m.at(f, p)[h0], sum1 += m.at(f, p)[h1], ++n;
    if (n == 0) continue;  // nothing observed: leave the frame where it is
    out[f].h0 = float(sum0 / n);
    out[f].h1 = float(sum1 / n);
    for (int p = 0; p < m.points; ++p) {
      m.at(f, p)[h0] -= out[f].h0;
      m.at(f, p)[h1] -= out[f].h1;
    }
  }
  return out;
}

void rotate_frames(Motion& m, const std::vector<float>& yaws) {
  for (int f = 0; f < m.frames && f < int(yaws.size()); ++f) {
    const double c = std::cos(double(yaws[f])), s = std::sin(-double(yaws[f]));
    for (int p = 0; p < m.points; ++p) rotate_point_about_up(m.at(f, p), m.up, c, s);
  }
}

std::vector<FrameTransform> remove_orientation(Motion& m) {
  const FacingGroups groups = require_facing_groups(m, "remove orientation");
  std::vector<FrameTransform> out = center_frames(m);
  const std::vector<float> yaws = facing_yaws(m, groups.left, groups.right);
  rotate_frames(m, yaws);
  for (int f = 0; f < m.frames; ++f) out[f].yaw = yaws[f];
  return out;
}

void place_frames(float* data, int frames, int points, UpAxis up,
                  const std::vector<FrameTransform>& transforms) {
  if (transforms.empty()) return;
  const auto [h0, h1] = horizontal_axes(up);
  for (int f = 0; f < frames; ++f) {
    const FrameTransform& t = transforms[std::min<size_t>(f, transforms.size() - 1)];
    const double c = std::cos(double(t.yaw)), s = std::sin(double(t.yaw));
    for (int p = 0; p < points; ++p) {
      float* q = data + (size_t(f) * points + p) * 3;
      rotate_point_about_up(q, up, c, s);
      q[h0] += t.h0;
      q[h1] += t.h1;
    }
  }
}

void NormalizeFit::apply(float* xyz, size_t count) const {
  for (size_t i = 0; i < count; ++i)
    for (int c = 0; c < 3; ++c) xyz[3 * i + c] = float((xyz[3 * i + c] - shift[c]) * scale);
}

void NormalizeFit::invert(float* xyz, size_t count) const {
  for (size_t i = 0; i < count; ++i)
    for (int c = 0; c < 3; ++c) xyz[3 * i + c] = float(xyz[3 * i + c] / scale + shift[c]);
}

NormalizeFit fit_unit_cube(const std::vector<Motion>& takes, bool keep_horizontal_origin) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
  double radius = 0;  // largest horizontal distance from the origin
  const UpAxis up = takes.empty() ? UpAxis::Y : takes[0].up;
  const auto [h0, h1] = horizontal_axes(up);
  for (const Motion& m : takes)
    for (int f = 0; f < m.frames; ++f)
      for (int p = 0; p < m.points; ++p) {
        if (!m.is_valid(f, p)) continue;
        const float* q = m.at(f, p);
        for (int c = 0; c < 3; ++c)
          lo[c] = std::min(lo[c], double(q[c])), hi[c] = std::max(hi[c], double(q[c]));
        radius = std::max(radius, std::hypot(double(q[h0]), double(q[h1])));
      }
  NormalizeFit fit;
  if (!(lo[0] <= hi[0])) return fit;  // no valid sample
  double half = 0;
  for (int c = 0; c < 3; ++c) {
    fit.shift[c] = float((lo[c] + hi[c]) / 2);
    half = std::max(half, (hi[c] - lo[c]) / 2);
  }
  if (keep_horizontal_origin) {
    const int v = up_index(up);
    fit.shift[h0] = fit.shift[h1] = 0.0f;
    half = std::max(radius, (hi[v] - lo[v]) / 2);
  }
  fit.scale = half > 0 ? 1.0 / (2 * half) : 1.0;
  return fit;
}

NormalizeFit normalize_to_unit_cube(Motion& m) {
  std::vector<Motion> one{m};
  NormalizeFit fit = fit_unit_cube(one);
  fit.apply(m.positions.data(), m.positions.size() / 3);
  if (m.skeleton)
    for (Vec3& o : m.skeleton->offsets)
      for (float& v : o) v = float(v * fit.scale);
  m.unit = Unit::Unknown;
  return fit;
}

}  // namespace choreo

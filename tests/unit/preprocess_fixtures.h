// Synthetic motion for the preprocess tests: a small named stick figure that walks a curved
// path while turning, with a known yaw per frame, so every step's effect can be checked exactly.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "motion/motion.h"
#include "preprocess/axes.h"

namespace choreo::test {

// Body-local points (lateral-left, up, forward) of a figure facing forward at yaw 0.
struct LocalPoint {
  const char* name;
  float left, up, forward;
};
inline const std::vector<LocalPoint>& figure_points() {
  static const std::vector<LocalPoint> pts = {
      {"Hips", 0, 100, 0},     {"UpperLeg_L", 10, 95, 0}, {"UpperLeg_R", -10, 95, 0},
      {"Foot_L", 12, 5, 8},    {"Foot_R", -12, 5, 8},     {"Head", 0, 170, 3},
      {"Hand_L", 30, 120, 20}, {"Hand_R", -35, 110, -10},
  };
  return pts;
}

inline float figure_yaw(int f) { return 0.05f * f; }  // turns ~1.6 times over 200 frames

// A Y-up figure in centimetres: frame f is the figure turned by figure_yaw(f) about +y and moved
// along a curved path. The per-point wiggle keeps the pose changing.
inline Motion walking_figure(int frames = 200, float fps = 30.0f) {
  const auto& pts = figure_points();
  Motion m(frames, int(pts.size()), fps);
  m.unit = Unit::Centimetre;
  for (int p = 0; p < m.points; ++p) m.names[p] = pts[p].name;
  for (int f = 0; f < frames; ++f) {
    const double c = std::cos(figure_yaw(f)), s = std::sin(figure_yaw(f));
    for (int p = 0; p < m.points; ++p) {
      float* q = m.at(f, p);
      // The hips (points 0..2) stay rigid so the facing is exactly figure_yaw(f).
      const float wiggle = p < 3 ? 0.0f : 3.0f * std::sin(0.1f * f + p);
      // Y-up: lateral-left is +x, forward is +z (axes.h: forward_angle).
      q[0] = pts[p].left + wiggle;
      q[1] = pts[p].up + 0.5f * wiggle;
      q[2] = pts[p].forward - wiggle;
      rotate_point_about_up(q, UpAxis::Y, c, s);
      q[0] += 100.0f * std::sin(0.02f * f);
      q[2] += 0.5f * f;
    }
  }
  return m;
}

inline double max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  double worst = a.size() == b.size() ? 0.0 : INFINITY;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i)
    worst = std::max(worst, double(std::abs(a[i] - b[i])));
  return worst;
}

}  // namespace choreo::test

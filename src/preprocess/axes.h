// Which coordinates are horizontal for a given up axis, and the one rotation about the vertical
// that every preprocessing step uses (right-handed about +up), so that orientation removal,
// augmentation and their inverses agree by construction.
#pragma once

#include <array>
#include <cmath>

#include "motion/motion.h"

namespace choreo {

inline int up_index(UpAxis up) { return up == UpAxis::Y ? 1 : 2; }

// The two horizontal axes in x, y, z order with the up axis skipped: Y-up (x, z), Z-up (x, y).
// FrameTransform::h0/h1 and offset_horizontal's d0/d1 follow this order.
inline std::array<int, 2> horizontal_axes(UpAxis up) {
  return up == UpAxis::Y ? std::array<int, 2>{0, 2} : std::array<int, 2>{0, 1};
}

// The horizontal axes (a, b) ordered so that a × b = +up: Y-up (z, x), Z-up (x, y). A positive
// angle about +up turns a toward b (the right-hand rule).
inline std::array<int, 2> rotation_plane(UpAxis up) {
  return up == UpAxis::Y ? std::array<int, 2>{2, 0} : std::array<int, 2>{0, 1};
}

// The direction a body faces after orientation removal, as an angle in the rotation plane:
// Y-up faces +z (angle 0, the BVH convention), Z-up faces -y (angle -π/2, Blender's). These are
// the same direction under convert_up_axis, so a yaw means the same thing in both.
inline double forward_angle(UpAxis up) { return up == UpAxis::Y ? 0.0 : -M_PI / 2; }

// Rotates one xyz point by the angle whose cosine and sine are (c, s) about +up through the
// origin.
inline void rotate_point_about_up(float* p, UpAxis up, double c, double s) {
  const auto [a, b] = rotation_plane(up);
  const double pa = p[a], pb = p[b];
  p[a] = float(c * pa - s * pb);
  p[b] = float(s * pa + c * pb);
}

}  // namespace choreo

// Rotation helpers for BVH export: Euler angles in any of the six Tait-Bryan channel orders, the
// Euler solution closest to the previous frame (so exported curves never flip by 180° or wrap
// at ±180°), and the rotation that best maps rest directions onto target directions (Kabsch).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace choreo {

using Mat3 = Eigen::Matrix3d;
using Vec3d = Eigen::Vector3d;

// True for "XYZ", "ZXY", ... (three distinct axes); BVH writes no other kind.
bool is_rotation_order(const std::string& order);

// R = R_order[0](a[0]) * R_order[1](a[1]) * R_order[2](a[2]), angles in radians, applied to
// column vectors: the BVH convention (the channel listed first is outermost).
Mat3 euler_to_matrix(const std::string& order, const Vec3d& angles);

// The angles (radians) of `r` in `order` that lie closest to `previous`: both Tait-Bryan
// solutions are tried, each angle unwrapped by whole turns towards `previous`. Near gimbal lock
// (middle angle ±90°) the first angle is held at its previous value.
Vec3d matrix_to_euler_near(const Mat3& r, const std::string& order, const Vec3d& previous);

// The rotation R minimising sum_i w_i |R a_i - b_i|^2 (Kabsch / orthogonal Procrustes, with
// the reflection case corrected). Returns false when the pairs span less than two directions.
bool fit_rotation(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b,
                  const std::vector<double>& w, Mat3& out);

// The smallest rotation taking direction `from` to direction `to` (both non-zero). For opposite
// directions it turns 180° about an axis perpendicular to `from`.
Mat3 swing_rotation(const Vec3d& from, const Vec3d& to);

// The twist part of `r` about the unit `axis` (swing-twist decomposition), radians in
// (-pi, pi]: R_axis(twist) is the rotation about `axis` closest to `r`.
double twist_angle(const Mat3& r, const Vec3d& axis);

// Rotation by `angle` radians about the unit `axis`.
Mat3 axis_angle(const Vec3d& axis, double angle);

// Angle of the rotation `r` in radians, in [0, pi].
double rotation_angle(const Mat3& r);

}  // namespace choreo

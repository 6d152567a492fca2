#include "export/rotation.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace choreo {

namespace {

int axis_index(char c) { return c == 'X' ? 0 : c == 'Y' ? 1 : 2; }

Mat3 axis_rotation(int axis, double angle) {
  return Eigen::AngleAxisd(angle, Vec3d::Unit(axis)).toRotationMatrix();
}

double unwrap_towards(double angle, double reference) {
  const double turn = 2.0 * M_PI;
  return angle + turn * std::round((reference - angle) / turn);
}

}  // namespace

bool is_rotation_order(const std::string& order) {
  if (order.size() != 3) return false;
  for (char c : order)
    if (c != 'X' && c != 'Y' && c != 'Z') return false;
  return order[0] != order[1] && order[1] != order[2] && order[0] != order[2];
}

Mat3 euler_to_matrix(const std::string& order, const Vec3d& angles) {
  Mat3 r = Mat3::Identity();
  for (int k = 0; k < 3; ++k) r = r * axis_rotation(axis_index(order[k]), angles[k]);
  return r;
}

Vec3d matrix_to_euler_near(const Mat3& r, const std::string& order, const Vec3d& previous) {
  const int i = axis_index(order[0]), j = axis_index(order[1]), k = axis_index(order[2]);
  // Parity: +1 for the cyclic orders XYZ, YZX, ZXY; -1 for the others.
  const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  const double sb = std::clamp(s * r(i, k), -1.0, 1.0);
  Vec3d first, second;
  if (std::abs(sb) > 1.0 - 1e-9) {
    // Gimbal lock: only a combination of the outer angles is defined. Keep the first angle and
    // solve the last from R_j(b)^T R_i(a)^T R = R_k(c).
    const double b = std::asin(sb);
    const double a = previous[0];
    const Mat3 m = axis_rotation(j, b).transpose() * axis_rotation(i, a).transpose() * r;
    const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
    const double c = std::atan2(m(k2, k1), m(k1, k1));
    first = second = Vec3d(a, b, c);
  } else {
    const double b = std::asin(sb);
    const double a = std::atan2(-s * r(j, k), r(k, k));
    const double c = std::atan2(-s * r(i, j), r(i, i));
    first = Vec3d(a, b, c);
    second = Vec3d(a + M_PI, M_PI - b, c + M_PI);
  }
  double best_cost = 1e300;
  Vec3d best = first;
  for (Vec3d cand : {first, second}) {
    for (int n = 0; n < 3; ++n) cand[n] = unwrap_towards(cand[n], previous[n]);
    const double cost = (cand - previous).squaredNorm();
    if (cost < best_cost) best_cost = cost, best = cand;
  }
  return best;
}

bool fit_rotation(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b,
                  const std::vector<double>& w, Mat3& out) {
  Mat3 h = Mat3::Zero();  // cross-covariance sum_i w_i b_i a_i^T
  for (size_t n = 0; n < a.size(); ++n) h += w[n] * b[n] * a[n].transpose();
  Eigen::JacobiSVD<Mat3> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec3d sv = svd.singularValues();
  // Rank < 2: the directions are collinear and the rotation about them is free.
  if (!(sv[0] > 0) || sv[1] < 1e-6 * sv[0]) return false;
  Mat3 d = Mat3::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1.0;
  out = svd.matrixU() * d * svd.matrixV().transpose();
  return true;
}

Mat3 swing_rotation(const Vec3d& from, const Vec3d& to) {
  const Vec3d f = from.normalized(), t = to.normalized();
  const double c = f.dot(t);
  if (c < -1.0 + 1e-12) {
    Vec3d axis = f.cross(Vec3d::UnitX());
    if (axis.norm() < 1e-6) axis = f.cross(Vec3d::UnitY());
    return Eigen::AngleAxisd(M_PI, axis.normalized()).toRotationMatrix();
  }
  return Eigen::Quaterniond::FromTwoVectors(f, t).toRotationMatrix();
}

double twist_angle(const Mat3& r, const Vec3d& axis) {
  const Eigen::Quaterniond q(r);
  return 2.0 * std::atan2(q.vec().dot(axis), q.w());
}

Mat3 axis_angle(const Vec3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

double rotation_angle(const Mat3& r) {
  return std::acos(std::clamp((r.trace() - 1.0) / 2.0, -1.0, 1.0));
}

}  // namespace choreo

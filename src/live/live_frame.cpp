#include "live/live_frame.h"

#include <Eigen/Geometry>
#include <cmath>

#include "export/rotation.h"

namespace choreo {

namespace {

// The change of axes from the take's to the receiver's: positions p' = C p, rotations C R Cᵀ.
Mat3 axes_change(UpAxis from, const ReceiverConvention& to) {
  Mat3 c = Mat3::Identity();
  if (from == UpAxis::Z && to.up == UpAxis::Y) c << 1, 0, 0, 0, 0, 1, 0, -1, 0;   // (x, z, -y)
  if (from == UpAxis::Y && to.up == UpAxis::Z) c << 1, 0, 0, 0, 0, -1, 0, 1, 0;   // (x, -z, y)
  if (to.left_handed) c.row(0) *= -1.0;
  return c;
}

std::vector<Mat3> world_rotations(const Motion& take, int frame) {
  const Skeleton& sk = *take.skeleton;
  const int n = take.points;
  std::vector<std::vector<int>> children(n);
  for (int j = 0; j < n; ++j)
    if (sk.parents[j] >= 0) children[sk.parents[j]].push_back(j);
  auto at = [&](int j) {
    const float* p = take.at(frame, j);
    return Vec3d(p[0], p[1], p[2]);
  };
  std::vector<Mat3> world(n, Mat3::Identity());
  for (int j = 0; j < n; ++j) {  // parents come before children
    const int parent = sk.parents[j];
    world[j] = parent >= 0 ? world[parent] : Mat3::Identity();
    std::vector<Vec3d> rest, now;
    for (int c : children[j]) {
      const Vec3d r(sk.offsets[c][0], sk.offsets[c][1], sk.offsets[c][2]);
      const Vec3d d = at(c) - at(j);
      if (r.norm() < 1e-9 || d.norm() < 1e-9 || !d.allFinite()) continue;
      rest.push_back(r.normalized());
      now.push_back(d.normalized());
    }
    Mat3 fit;
    if (rest.size() >= 2 && fit_rotation(rest, now, std::vector<double>(rest.size(), 1.0), fit))
      world[j] = fit;
    else if (!rest.empty())
      world[j] = swing_rotation(rest[0], now[0]);
  }
  return world;
}

bool has_full_skeleton(const Motion& take) {
  return take.skeleton && int(take.skeleton->parents.size()) == take.points &&
         int(take.skeleton->offsets.size()) == take.points;
}

}  // namespace

LiveBody live_body(const Motion& like) {
  LiveBody body;
  body.names = like.names;
  if (has_full_skeleton(like)) body.parents = like.skeleton->parents;
  return body;
}

LiveFrame make_live_frame(const Motion& take, int frame, const ReceiverConvention& to) {
  const Unit from_unit = take.unit == Unit::Unknown ? Unit::Metre : take.unit;
  const double scale = millimetres_per_unit(from_unit) / millimetres_per_unit(to.unit);
  const Mat3 c = axes_change(take.up, to);
  LiveFrame out;
  out.positions.resize(size_t(take.points) * 3);
  for (int j = 0; j < take.points; ++j) {
    const float* p = take.at(frame, j);
    const Vec3d q = c * Vec3d(p[0], p[1], p[2]) * scale;
    for (int k = 0; k < 3; ++k) out.positions[size_t(j) * 3 + k] = float(q[k]);
  }
  if (!has_full_skeleton(take)) return out;
  const std::vector<Mat3> world = world_rotations(take, frame);
  out.rotations.resize(size_t(take.points) * 4);
  for (int j = 0; j < take.points; ++j) {
    const Eigen::Quaterniond q(Mat3(c * world[j] * c.transpose()));
    float* r = &out.rotations[size_t(j) * 4];
    r[0] = float(q.w()), r[1] = float(q.x()), r[2] = float(q.y()), r[3] = float(q.z());
  }
  return out;
}

void room_positions(const LiveFrame& frame, const ReceiverConvention& from, const Motion& like,
                    float* out) {
  const Unit to_unit = like.unit == Unit::Unknown ? Unit::Metre : like.unit;
  const double scale = millimetres_per_unit(from.unit) / millimetres_per_unit(to_unit);
  // axes_change is orthogonal (a rotation, or one with x mirrored): its transpose undoes it.
  const Mat3 back = axes_change(like.up, from).transpose();
  for (size_t j = 0; j * 3 + 2 < frame.positions.size(); ++j) {
    const float* p = &frame.positions[j * 3];
    const Vec3d q = back * Vec3d(p[0], p[1], p[2]) * scale;
    for (int k = 0; k < 3; ++k) out[j * 3 + k] = float(q[k]);
  }
}

LiveFrame blend_live_frames(const LiveFrame& a, const LiveFrame& b, float w) {
  LiveFrame out = a;
  for (size_t i = 0; i < out.positions.size() && i < b.positions.size(); ++i)
    out.positions[i] = a.positions[i] + w * (b.positions[i] - a.positions[i]);
  if (a.rotations.size() != b.rotations.size()) return out;
  for (size_t j = 0; j + 3 < out.rotations.size(); j += 4) {
    const float* qa = &a.rotations[j];
    const float* qb = &b.rotations[j];
    const float dot = qa[0] * qb[0] + qa[1] * qb[1] + qa[2] * qb[2] + qa[3] * qb[3];
    const float sign = dot < 0 ? -1.0f : 1.0f;  // q and -q are the same rotation
    float norm = 0;
    for (int k = 0; k < 4; ++k) {
      out.rotations[j + k] = qa[k] + w * (sign * qb[k] - qa[k]);
      norm += out.rotations[j + k] * out.rotations[j + k];
    }
    norm = std::sqrt(norm);
    if (norm > 0)
      for (int k = 0; k < 4; ++k) out.rotations[j + k] /= norm;
  }
  return out;
}

}  // namespace choreo

#include "export/bvh_export.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "export/rotation.h"
#include "motion/error.h"

namespace choreo {

namespace {

constexpr double kDegrees = 180.0 / M_PI;

enum class Rotation { Full, Aimed, Leaf, Held };

// BVH is Y-up by convention (Blender's importer assumes it): a Z-up take is turned so that its
// +Z becomes +Y, keeping the frame right-handed: (x, y, z) -> (x, z, -y).
Vec3d to_y_up(const Vec3d& v, UpAxis up) {
  return up == UpAxis::Z ? Vec3d(v[0], v[2], -v[1]) : v;
}

bool is_default_name(const std::string& s, int index) { return s == "p" + std::to_string(index); }

std::string bvh_name(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '{' || c == '}') c = '_';
  return out.empty() ? "joint" : out;
}

std::string join(const std::vector<std::string>& names, size_t limit = 12) {
  std::string out;
  for (size_t i = 0; i < names.size() && i < limit; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > limit) out += fmt::format(" and {} more", names.size() - limit);
  return out;
}

}  // namespace

BvhExport fit_bvh(const Motion& motion, const Motion& skeleton_source,
                  const BvhExportOptions& options, const std::string& name) {
  if (!skeleton_source.skeleton)
    throw_bad_argument(name + ": the skeleton source has no hierarchy");
  const Skeleton& sk = *skeleton_source.skeleton;
  const int n = int(sk.parents.size());
  if (!options.rotation_order.empty() && !is_rotation_order(options.rotation_order))
    throw_bad_argument("rotation_order must be one of XYZ XZY YXZ YZX ZXY ZYX, got '" +
                       options.rotation_order + "'");

  // Joints vs End Sites: a BVH End Site is a leaf point without channels.
  std::vector<std::vector<int>> children(n);
  for (int i = 0; i < n; ++i)
    if (sk.parents[i] >= 0) children[sk.parents[i]].push_back(i);
  std::vector<bool> end_site(n, false);
  if (!sk.channels.empty())
    for (int i = 0; i < n; ++i)
      end_site[i] = sk.parents[i] >= 0 && children[i].empty() && sk.channels[i].names.empty();

  // Match the take's points to the skeleton's points.
  std::vector<int> target(n, -1);
  {
    std::unordered_map<std::string, int> by_name;
    for (int p = 0; p < motion.points; ++p) by_name.emplace(motion.names[p], p);
    int joints = 0, matched = 0;
    for (int i = 0; i < n; ++i) {
      auto it = by_name.find(skeleton_source.names[i]);
      if (it != by_name.end()) target[i] = it->second, matched += !end_site[i];
      joints += !end_site[i];
    }
    bool default_names = true;
    for (int p = 0; p < motion.points; ++p) default_names = default_names && is_default_name(motion.names[p], p);
    if (matched == 0 && default_names && (motion.points == joints || motion.points == n)) {
      int p = 0;
      for (int i = 0; i < n; ++i)
        if (motion.points == n || !end_site[i]) target[i] = p++;
    }
    std::vector<std::string> missing;
    for (int i = 0; i < n; ++i)
      if (!end_site[i] && target[i] < 0) missing.push_back(skeleton_source.names[i]);
    if (!missing.empty())
      throw_bad_input(name, fmt::format("does not match the skeleton: missing {} of its {} joints: {}",
                                        missing.size(), joints, join(missing)));
  }

  // Units: rest offsets in the take's unit; written values in the output unit.
  // A take of unknown unit (NPY, CSV) is taken to be in its skeleton's unit.
  const Unit take_unit = motion.unit != Unit::Unknown ? motion.unit : skeleton_source.unit;
  const double take_mm = millimetres_per_unit(take_unit);
  const double skel_mm = millimetres_per_unit(skeleton_source.unit);
  const double offset_scale = (take_mm > 0 && skel_mm > 0) ? skel_mm / take_mm : 1.0;
  double out_scale = 1.0;
  if (options.unit != Unit::Unknown && options.unit != take_unit) {
    if (take_mm == 0)
      throw_bad_argument(name + ": cannot convert to " + to_string(options.unit) +
                         ": the take's unit is unknown");
    out_scale = take_mm / millimetres_per_unit(options.unit);
  }

  std::vector<Vec3d> rest(n);
  for (int i = 0; i < n; ++i)
    rest[i] = to_y_up(Vec3d(sk.offsets[i][0], sk.offsets[i][1], sk.offsets[i][2]),
                      skeleton_source.up) * offset_scale;

  const int frames = motion.frames;
  auto good = [&](int f, int i) {
    const int p = target[i];
    if (p < 0 || !motion.is_valid(f, p)) return false;
    const float* v = motion.at(f, p);
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
  };
  auto observed = [&](int f, int i) {
    const float* v = motion.at(f, target[i]);
    return to_y_up(Vec3d(v[0], v[1], v[2]), motion.up);
  };

  // The output joints (End Sites fold into their parent's End Site offset).
  BvhExport result;
  BvhTake& take = result.take;
  std::vector<int> out_index(n, -1);
  for (int i = 0; i < n; ++i) {
    if (end_site[i]) continue;
    BvhJoint j;
    j.name = bvh_name(skeleton_source.names[i]);
    j.parent = sk.parents[i] >= 0 ? out_index[sk.parents[i]] : -1;
    for (int k = 0; k < 3; ++k) j.offset[k] = rest[i][k] * out_scale;
    if (!options.rotation_order.empty())
      j.rotation_order = options.rotation_order;
    else if (!sk.channels.empty() && is_rotation_order(sk.channels[i].rotation_order))
      j.rotation_order = sk.channels[i].rotation_order;
    j.translation = sk.parents[i] < 0;
    out_index[i] = int(take.joints.size());
    take.joints.push_back(j);
  }
  for (int i = 0; i < n; ++i)
    if (end_site[i] && out_index[sk.parents[i]] >= 0) {
      BvhJoint& parent = take.joints[out_index[sk.parents[i]]];
      for (int k = 0; k < 3; ++k) parent.end_site[k] = rest[i][k] * out_scale;
    }

  // Free joints: translation channels in the source, and source positions that contradict the
  // rest offset (the distance to the parent changes over the skeleton's own take, or differs
  // from the offset): e.g. Bandai-Namco's Hips, which move freely under a fixed joint_Root.
  // Judged on the skeleton's take, not on `motion`, so that a generated take's slightly
  // stretchy bones still export as rigid ones.
  double size = 0.0;
  for (int i = 0; i < n; ++i) size = std::max(size, rest[i].norm());
  std::vector<bool> free_joint(n, false);
  for (int i = 0; i < n; ++i) {
    const int p = sk.parents[i];
    if (p < 0 || end_site[i] || sk.channels.empty() || !sk.channels[i].has_translation) continue;
    double lo = 1e300, hi = -1e300;
    for (int f = 0; f < skeleton_source.frames; ++f) {
      const float *a = skeleton_source.at(f, i), *b = skeleton_source.at(f, p);
      const double d = Vec3d(a[0] - b[0], a[1] - b[1], a[2] - b[2]).norm() * offset_scale;
      if (std::isfinite(d)) lo = std::min(lo, d), hi = std::max(hi, d);
    }
    if (lo > hi) continue;
    const double rest_length = rest[i].norm();
    const double tolerance = options.free_joint_tolerance * std::max(rest_length, 0.01 * size);
    if (hi - lo > tolerance || std::abs(hi - rest_length) > tolerance ||
        std::abs(lo - rest_length) > tolerance) {
      free_joint[i] = true;
      take.joints[out_index[i]].translation = true;
      result.stats.free_joints.push_back(skeleton_source.names[i]);
    }
  }

  // A bone whose rest offset is (nearly) zero cannot tell its parent's rotation.
  const double tiny = std::max(size, 1e-12) * 1e-6;

  take.frames = frames;
  take.frame_time = 1.0 / motion.fps;
  const int channels = channel_count(take);
  const std::vector<int> first_channel = channel_offsets(take);
  take.values.assign(size_t(frames) * channels, 0.0);

  std::vector<Mat3> local_prev(n, Mat3::Identity());
  std::vector<Vec3d> angles_prev(n, Vec3d::Zero());
  std::vector<Vec3d> translation_prev(n);
  for (int i = 0; i < n; ++i) translation_prev[i] = rest[i];
  std::vector<Mat3> global(n);
  std::vector<Vec3d> pos(n);
  double error_sum = 0.0;
  size_t error_count = 0;

  // Directions from joint i (at `at`) to its constraining children: rest (unit, i's frame)
  // and observed (unit, world). `missing` when a child is unobserved or coincides with i.
  struct Aim {
    std::vector<Vec3d> from, to;
    std::vector<int> child;
    bool missing = false;
    int longest = -1;
  };
  auto aim = [&](int i, int f, const Vec3d& at) {
    Aim a;
    double longest_length = 0.0;
    for (int c : children[i]) {
      if (free_joint[c] || rest[c].norm() < tiny || target[c] < 0) continue;
      if (!good(f, c) || !good(f, i)) {
        a.missing = true;
        continue;
      }
      const Vec3d d = observed(f, c) - at;
      if (!(d.norm() > tiny)) {
        a.missing = true;
        continue;
      }
      a.from.push_back(rest[c].normalized());
      a.to.push_back(d.normalized());
      a.child.push_back(c);
      if (rest[c].norm() > longest_length) a.longest = int(a.from.size()) - 1, longest_length = rest[c].norm();
    }
    return a;
  };
  // A full rotation from two or more child directions (Kabsch), each weighted by its squared
  // bone length: the least-squares fit of the children's positions.
  auto full_rotation = [&](const Aim& a, Mat3& rot) {
    if (a.missing || a.from.size() < 2) return false;
    std::vector<double> w;
    for (int c : a.child) w.push_back(rest[c].squaredNorm());
    return fit_rotation(a.from, a.to, w, rot);
  };
  auto solve_rotation = [&](int i, int f, const Vec3d& at, const Mat3& parent_rot, Mat3& rot) {
    const Mat3 reference = parent_rot * local_prev[i];
    rot = reference;
    const Aim a = aim(i, f, at);
    if (a.missing) return Rotation::Held;
    if (a.from.empty()) return Rotation::Leaf;
    if (full_rotation(a, rot)) return Rotation::Full;
    // One bone to aim: the swing from the rest pose (in the parent's frame) has no drift but is
    // undefined when the bone points opposite its rest direction; the swing from the previous
    // frame is continuous everywhere but lets twist wander. Use the first, fading into the
    // second as the bone turns past 100..160° from rest.
    const int k = a.longest;
    const Vec3d rest_dir = parent_rot * a.from[k];
    const Mat3 from_rest = swing_rotation(rest_dir, a.to[k]) * parent_rot;
    const Mat3 from_prev = swing_rotation(reference * a.from[k], a.to[k]) * reference;
    const double away = std::acos(std::clamp(rest_dir.dot(a.to[k]), -1.0, 1.0)) * kDegrees;
    const double w = std::clamp((away - 100.0) / 60.0, 0.0, 1.0);
    const double blend = w * w * (3 - 2 * w);
    rot = axis_angle(a.to[k], blend * twist_angle(from_prev * from_rest.transpose(), a.to[k])) *
          from_rest;
    // Twist from the child: when the child's own rotation is fully determined (a chest under a
    // spine, a hand with fingers under a forearm), turn about the bone so that the child's local
    // rotation is as small as possible.
    const int c = a.child[k];
    bool child_has_free = false;
    for (int g : children[i]) child_has_free = child_has_free || free_joint[g];
    Mat3 child_rot;
    if (!child_has_free && a.from.size() == 1 &&
        full_rotation(aim(c, f, at + rot * rest[c]), child_rot))
      rot = axis_angle(a.to[k], twist_angle(child_rot * rot.transpose(), a.to[k])) * rot;
    return Rotation::Aimed;
  };

  for (int f = 0; f < frames; ++f) {
    bool degenerate = false;
    double* row = &take.values[size_t(f) * channels];
    for (int i = 0; i < n; ++i) {
      const int p = sk.parents[i];
      const Mat3 parent_rot = p >= 0 ? global[p] : Mat3::Identity();
      // Where the re-imported joint will be.
      if (p < 0 || free_joint[i]) {
        if (good(f, i)) {
          const Vec3d world = observed(f, i);
          translation_prev[i] = p < 0 ? world : Vec3d(parent_rot.transpose() * (world - pos[p]));
        } else {
          degenerate = true;
        }
        pos[i] = p < 0 ? translation_prev[i] : Vec3d(pos[p] + parent_rot * translation_prev[i]);
      } else {
        pos[i] = pos[p] + parent_rot * rest[i];
      }
      if (target[i] >= 0 && good(f, i)) {
        const double e = (pos[i] - observed(f, i)).norm();
        error_sum += e, ++error_count;
        if (e > result.stats.max_error)
          result.stats.max_error = e, result.stats.max_error_joint = skeleton_source.names[i],
          result.stats.max_error_frame = f;
      }
      if (end_site[i]) continue;

      Mat3 rot;
      const Rotation found = solve_rotation(i, f, pos[i], parent_rot, rot);
      degenerate = degenerate || found == Rotation::Held;
      global[i] = rot;
      const Mat3 local = parent_rot.transpose() * rot;
      local_prev[i] = local;
      const BvhJoint& j = take.joints[out_index[i]];
      const Vec3d angles = matrix_to_euler_near(local, j.rotation_order, angles_prev[i]);
      angles_prev[i] = angles;
      double* out = row + first_channel[out_index[i]];
      if (j.translation) {
        for (int k = 0; k < 3; ++k) out[k] = translation_prev[i][k] * out_scale;
        out += 3;
      }
      for (int k = 0; k < 3; ++k) out[k] = angles[k] * kDegrees;
    }
    result.stats.degenerate_frames += degenerate;
  }
  result.stats.frames = frames;
  result.stats.joints = int(take.joints.size());
  result.stats.mean_error = error_count ? error_sum / double(error_count) : 0.0;
  result.stats.mm_per_unit = take_mm;
  return result;
}

}  // namespace choreo

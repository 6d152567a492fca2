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

// Directions from joint i (at `at`) to its constraining children: rest (unit, i's frame)
// and observed (unit, world). `missing` when a child is unobserved or coincides with i.
struct Aim {
  std::vector<Vec3d> from, to;
  std::vector<int> child;
  bool missing = false;
  int longest = -1;
};

// One fit, in named steps: the skeleton's joints and End Sites, which point of the take each
// follows, the units, the output joints, the free joints, then frame by frame the rotations,
// each frame starting from what the previous one solved.
class BvhFit {
 public:
  BvhFit(const Motion& motion, const Motion& skeleton_source, const BvhExportOptions& options,
         const std::string& name)
      : motion_(motion),
        source_(skeleton_source),
        options_(options),
        name_(name),
        sk_(*skeleton_source.skeleton),
        n_(int(sk_.parents.size())) {}

  BvhExport run() {
    find_end_sites();
    match_points();
    choose_units();
    build_joints();
    find_free_joints();
    start_frames();
    for (int f = 0; f < motion_.frames; ++f) fit_frame(f);
    result_.stats.frames = motion_.frames;
    result_.stats.joints = int(result_.take.joints.size());
    result_.stats.mean_error = error_count_ ? error_sum_ / double(error_count_) : 0.0;
    result_.stats.mm_per_unit = take_mm_;
    return std::move(result_);
  }

 private:
  // Joints vs End Sites: a BVH End Site is a leaf point without channels.
  void find_end_sites() {
    children_.assign(n_, {});
    for (int i = 0; i < n_; ++i)
      if (sk_.parents[i] >= 0) children_[sk_.parents[i]].push_back(i);
    end_site_.assign(n_, false);
    if (!sk_.channels.empty())
      for (int i = 0; i < n_; ++i)
        end_site_[i] = sk_.parents[i] >= 0 && children_[i].empty() && sk_.channels[i].names.empty();
  }

  // Match the take's points to the skeleton's points.
  void match_points() {
    target_.assign(n_, -1);
    std::unordered_map<std::string, int> by_name;
    for (int p = 0; p < motion_.points; ++p) by_name.emplace(motion_.names[p], p);
    int joints = 0, matched = 0;
    for (int i = 0; i < n_; ++i) {
      auto it = by_name.find(source_.names[i]);
      if (it != by_name.end()) target_[i] = it->second, matched += !end_site_[i];
      joints += !end_site_[i];
    }
    bool default_names = true;
    for (int p = 0; p < motion_.points; ++p)
      default_names = default_names && is_default_name(motion_.names[p], p);
    if (matched == 0 && default_names && (motion_.points == joints || motion_.points == n_)) {
      int p = 0;
      for (int i = 0; i < n_; ++i)
        if (motion_.points == n_ || !end_site_[i]) target_[i] = p++;
    }
    std::vector<std::string> missing;
    for (int i = 0; i < n_; ++i)
      if (!end_site_[i] && target_[i] < 0) missing.push_back(source_.names[i]);
    if (!missing.empty())
      throw_bad_input(name_,
                      fmt::format("does not match the skeleton: missing {} of its {} joints: {}",
                                  missing.size(), joints, join(missing)));
  }

  // Units: rest offsets in the take's unit; written values in the output unit.
  // A take of unknown unit (NPY, CSV) is taken to be in its skeleton's unit.
  void choose_units() {
    const Unit take_unit = motion_.unit != Unit::Unknown ? motion_.unit : source_.unit;
    take_mm_ = millimetres_per_unit(take_unit);
    const double skel_mm = millimetres_per_unit(source_.unit);
    offset_scale_ = (take_mm_ > 0 && skel_mm > 0) ? skel_mm / take_mm_ : 1.0;
    out_scale_ = 1.0;
    if (options_.unit != Unit::Unknown && options_.unit != take_unit) {
      if (take_mm_ == 0)
        throw_bad_argument(name_ + ": cannot convert to " + to_string(options_.unit) +
                           ": the take's unit is unknown");
      out_scale_ = take_mm_ / millimetres_per_unit(options_.unit);
    }
    rest_.resize(n_);
    for (int i = 0; i < n_; ++i)
      rest_[i] =
          to_y_up(Vec3d(sk_.offsets[i][0], sk_.offsets[i][1], sk_.offsets[i][2]), source_.up) *
          offset_scale_;
  }

  // The output joints (End Sites fold into their parent's End Site offset).
  void build_joints() {
    BvhTake& take = result_.take;
    out_index_.assign(n_, -1);
    for (int i = 0; i < n_; ++i) {
      if (end_site_[i]) continue;
      BvhJoint j;
      j.name = bvh_name(source_.names[i]);
      j.parent = sk_.parents[i] >= 0 ? out_index_[sk_.parents[i]] : -1;
      for (int k = 0; k < 3; ++k) j.offset[k] = rest_[i][k] * out_scale_;
      if (!options_.rotation_order.empty())
        j.rotation_order = options_.rotation_order;
      else if (!sk_.channels.empty() && is_rotation_order(sk_.channels[i].rotation_order))
        j.rotation_order = sk_.channels[i].rotation_order;
      j.translation = sk_.parents[i] < 0;
      out_index_[i] = int(take.joints.size());
      take.joints.push_back(j);
    }
    for (int i = 0; i < n_; ++i)
      if (end_site_[i] && out_index_[sk_.parents[i]] >= 0) {
        BvhJoint& parent = take.joints[out_index_[sk_.parents[i]]];
        for (int k = 0; k < 3; ++k) parent.end_site[k] = rest_[i][k] * out_scale_;
      }
  }

  // Free joints: translation channels in the source, and source positions that contradict the
  // rest offset (the distance to the parent changes over the skeleton's own take, or differs
  // from the offset): e.g. Bandai-Namco's Hips, which move freely under a fixed joint_Root.
  // Judged on the skeleton's take, not on `motion`, so that a generated take's slightly
  // stretchy bones still export as rigid ones.
  void find_free_joints() {
    double size = 0.0;
    for (int i = 0; i < n_; ++i) size = std::max(size, rest_[i].norm());
    free_joint_.assign(n_, false);
    for (int i = 0; i < n_; ++i) {
      const int p = sk_.parents[i];
      if (p < 0 || end_site_[i] || sk_.channels.empty() || !sk_.channels[i].has_translation)
        continue;
      double lo = 1e300, hi = -1e300;
      for (int f = 0; f < source_.frames; ++f) {
        const float *a = source_.at(f, i), *b = source_.at(f, p);
        const double d = Vec3d(a[0] - b[0], a[1] - b[1], a[2] - b[2]).norm() * offset_scale_;
        if (std::isfinite(d)) lo = std::min(lo, d), hi = std::max(hi, d);
      }
      if (lo > hi) continue;
      const double rest_length = rest_[i].norm();
      const double tolerance = options_.free_joint_tolerance * std::max(rest_length, 0.01 * size);
      if (hi - lo > tolerance || std::abs(hi - rest_length) > tolerance ||
          std::abs(lo - rest_length) > tolerance) {
        free_joint_[i] = true;
        result_.take.joints[out_index_[i]].translation = true;
        result_.stats.free_joints.push_back(source_.names[i]);
      }
    }
    // A bone whose rest offset is (nearly) zero cannot tell its parent's rotation.
    tiny_ = std::max(size, 1e-12) * 1e-6;
  }

  // The channel table, and the previous-frame state the first frame starts from: rest pose.
  void start_frames() {
    BvhTake& take = result_.take;
    take.frames = motion_.frames;
    take.frame_time = 1.0 / motion_.fps;
    channels_ = channel_count(take);
    first_channel_ = channel_offsets(take);
    take.values.assign(size_t(motion_.frames) * channels_, 0.0);
    local_prev_.assign(n_, Mat3::Identity());
    angles_prev_.assign(n_, Vec3d::Zero());
    translation_prev_.resize(n_);
    for (int i = 0; i < n_; ++i) translation_prev_[i] = rest_[i];
    global_.resize(n_);
    pos_.resize(n_);
  }

  bool good(int f, int i) const {
    const int p = target_[i];
    if (p < 0 || !motion_.is_valid(f, p)) return false;
    const float* v = motion_.at(f, p);
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
  }

  Vec3d observed(int f, int i) const {
    const float* v = motion_.at(f, target_[i]);
    return to_y_up(Vec3d(v[0], v[1], v[2]), motion_.up);
  }

  Aim aim(int i, int f, const Vec3d& at) const {
    Aim a;
    double longest_length = 0.0;
    for (int c : children_[i]) {
      if (free_joint_[c] || rest_[c].norm() < tiny_ || target_[c] < 0) continue;
      if (!good(f, c) || !good(f, i)) {
        a.missing = true;
        continue;
      }
      const Vec3d d = observed(f, c) - at;
      if (!(d.norm() > tiny_)) {
        a.missing = true;
        continue;
      }
      a.from.push_back(rest_[c].normalized());
      a.to.push_back(d.normalized());
      a.child.push_back(c);
      if (rest_[c].norm() > longest_length)
        a.longest = int(a.from.size()) - 1, longest_length = rest_[c].norm();
    }
    return a;
  }

  // A full rotation from two or more child directions (Kabsch), each weighted by its squared
  // bone length: the least-squares fit of the children's positions.
  bool full_rotation(const Aim& a, Mat3& rot) const {
    if (a.missing || a.from.size() < 2) return false;
    std::vector<double> w;
    for (int c : a.child) w.push_back(rest_[c].squaredNorm());
    return fit_rotation(a.from, a.to, w, rot);
  }

  Rotation solve_rotation(int i, int f, const Vec3d& at, const Mat3& parent_rot, Mat3& rot) const {
    const Mat3 reference = parent_rot * local_prev_[i];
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
    for (int g : children_[i]) child_has_free = child_has_free || free_joint_[g];
    Mat3 child_rot;
    if (!child_has_free && a.from.size() == 1 &&
        full_rotation(aim(c, f, at + rot * rest_[c]), child_rot))
      rot = axis_angle(a.to[k], twist_angle(child_rot * rot.transpose(), a.to[k])) * rot;
    return Rotation::Aimed;
  }

  // Where joint i of frame f will be once re-imported (parents first), and its error there.
  void place_joint(int f, int i, const Mat3& parent_rot, bool& degenerate) {
    const int p = sk_.parents[i];
    if (p < 0 || free_joint_[i]) {
      if (good(f, i)) {
        const Vec3d world = observed(f, i);
        translation_prev_[i] = p < 0 ? world : Vec3d(parent_rot.transpose() * (world - pos_[p]));
      } else {
        degenerate = true;
      }
      pos_[i] = p < 0 ? translation_prev_[i] : Vec3d(pos_[p] + parent_rot * translation_prev_[i]);
    } else {
      pos_[i] = pos_[p] + parent_rot * rest_[i];
    }
    if (target_[i] >= 0 && good(f, i)) {
      const double e = (pos_[i] - observed(f, i)).norm();
      error_sum_ += e, ++error_count_;
      BvhExportStats& stats = result_.stats;
      if (e > stats.max_error)
        stats.max_error = e, stats.max_error_joint = source_.names[i], stats.max_error_frame = f;
    }
  }

  void fit_frame(int f) {
    BvhTake& take = result_.take;
    bool degenerate = false;
    double* row = &take.values[size_t(f) * channels_];
    for (int i = 0; i < n_; ++i) {
      const int p = sk_.parents[i];
      const Mat3 parent_rot = p >= 0 ? global_[p] : Mat3::Identity();
      place_joint(f, i, parent_rot, degenerate);
      if (end_site_[i]) continue;

      Mat3 rot;
      const Rotation found = solve_rotation(i, f, pos_[i], parent_rot, rot);
      degenerate = degenerate || found == Rotation::Held;
      global_[i] = rot;
      const Mat3 local = parent_rot.transpose() * rot;
      local_prev_[i] = local;
      const BvhJoint& j = take.joints[out_index_[i]];
      const Vec3d angles = matrix_to_euler_near(local, j.rotation_order, angles_prev_[i]);
      angles_prev_[i] = angles;
      double* out = row + first_channel_[out_index_[i]];
      if (j.translation) {
        for (int k = 0; k < 3; ++k) out[k] = translation_prev_[i][k] * out_scale_;
        out += 3;
      }
      for (int k = 0; k < 3; ++k) out[k] = angles[k] * kDegrees;
    }
    result_.stats.degenerate_frames += degenerate;
  }

  const Motion& motion_;
  const Motion& source_;  // the skeleton's take: hierarchy, rest offsets, its own positions
  const BvhExportOptions& options_;
  const std::string& name_;
  const Skeleton& sk_;
  const int n_;

  std::vector<std::vector<int>> children_;
  std::vector<bool> end_site_;
  std::vector<int> target_;  // the take's point each skeleton point follows; -1 none
  double take_mm_ = 0.0, offset_scale_ = 1.0, out_scale_ = 1.0;
  std::vector<Vec3d> rest_;     // rest offsets, Y up, in the take's unit
  std::vector<int> out_index_;  // skeleton point -> output joint; -1 for End Sites
  std::vector<bool> free_joint_;
  double tiny_ = 0.0;
  int channels_ = 0;
  std::vector<int> first_channel_;

  // The previous frame's solution, which the next one continues.
  std::vector<Mat3> local_prev_;
  std::vector<Vec3d> angles_prev_;
  std::vector<Vec3d> translation_prev_;
  std::vector<Mat3> global_;
  std::vector<Vec3d> pos_;
  double error_sum_ = 0.0;
  size_t error_count_ = 0;
  BvhExport result_;
};

}  // namespace

BvhExport fit_bvh(const Motion& motion, const Motion& skeleton_source,
                  const BvhExportOptions& options, const std::string& name) {
  if (!skeleton_source.skeleton)
    throw_bad_argument(name + ": the skeleton source has no hierarchy");
  if (!options.rotation_order.empty() && !is_rotation_order(options.rotation_order))
    throw_bad_argument("rotation_order must be one of XYZ XZY YXZ YZX ZXY ZYX, got '" +
                       options.rotation_order + "'");
  return BvhFit(motion, skeleton_source, options, name).run();
}

}  // namespace choreo

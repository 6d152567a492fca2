// BVH export of point positions: fits joint rotations to positions so that the result is a
// proper BVH hierarchy (Blender, Unity, MotionBuilder) whose forward kinematics reproduce the
// take. Bone lengths are the skeleton's rest offsets; the root gets translation + rotation,
// every other joint three rotation channels.
//
//   Motion take = read_motion("generated.npy");
//   Motion skel = read_motion("training.bvh", {.bvh_end_sites = true});
//   BvhExport out = fit_bvh(take, skel, {});            // or skel = take when it kept one
//   write_file_atomically("generated.bvh", format_bvh(out.take));
// (character_export.h chooses the skeleton for a take and writes the file.)
//
// How a joint's rotation is found (per frame, parents first, aiming each bone from where the
// re-imported parent will actually be, so errors never accumulate down a chain):
//   * two or more children in different directions (hips, chest): the rotation that best maps
//     the rest offsets onto the observed child directions (Kabsch);
//   * one child (or collinear children): the smallest swing that aims the bone, applied to the
//     joint's previous-frame rotation, so twist is carried over frame to frame (continuity);
//   * no child: the previous rotation (identity), i.e. the leaf follows its parent;
//   * a degenerate frame (NaN, masked, or coincident joints): the last good rotation is held.
// Euler angles are the solution nearest the previous frame, unwrapped, so curves never flip.
#pragma once

#include <string>
#include <vector>

#include "export/bvh_writer.h"
#include "motion/motion.h"

namespace choreo {

struct BvhExportOptions {
  // "" keeps each joint's rotation order from the skeleton's BVH (ZXY where it has none);
  // otherwise one of XYZ XZY YXZ YZX ZXY ZYX for every joint.
  std::string rotation_order;
  // Unit of the written file; Unknown keeps the take's unit.
  Unit unit = Unit::Unknown;
  // A non-root joint that had translation channels in the skeleton's BVH keeps them when, over
  // the skeleton's own take, its distance to its parent strays from its rest offset length by
  // more than this fraction (e.g. Bandai-Namco's Hips, which move freely under a fixed
  // joint_Root). Every other joint gets 3 rotation channels and its rest offset.
  double free_joint_tolerance = 1e-3;
};

struct BvhExportStats {
  int frames = 0;
  int joints = 0;
  int degenerate_frames = 0;                 // frames where some joint held its last rotation
  std::vector<std::string> free_joints;      // non-root joints written with translation channels
  // Forward kinematics of the written channels against the input positions, over observed
  // samples of joints present in the take, in the take's unit (see mm_per_unit).
  double mean_error = 0.0;
  double max_error = 0.0;
  std::string max_error_joint;
  int max_error_frame = 0;
  double mm_per_unit = 0.0;                  // 0 when the take's unit is unknown
};

struct BvhExport {
  BvhTake take;
  BvhExportStats stats;
};

// `skeleton` supplies the hierarchy and rest offsets (its skeleton must be set; its positions
// are not used). Its points that carry no BVH channels are End Sites. Points of `motion` are
// matched to joints by name (or by index when `motion` has the default names p0..pN-1 and
// exactly as many points as the skeleton has joints). `name` prefixes error messages. Throws
// (BadInput) naming the missing joints when the take lacks some of the skeleton's joints.
BvhExport fit_bvh(const Motion& motion, const Motion& skeleton, const BvhExportOptions& options,
                  const std::string& name = "motion");

}  // namespace choreo

// Joint centres and a skeleton from Vicon markers (no hierarchy in the file): the documented
// Plug-in-Gait-style mapping of docs/export.md, for the paper's 53 markers
// (shared/reference/vicon-53-markers.md) and the Plug-in-Gait lower-body variant (LASI RASI
// LPSI RPSI LKNE LANK LTOE ...). Each joint is the mean of a marker group; the hip joints are
// placed from the pelvis markers. Rest offsets: median bone lengths over the take, in the
// directions of the first frame where every joint is observed.
//
//   Motion joints = joints_from_markers(read_motion("take.c3d"), "take.c3d");
//   BvhExport out = fit_bvh(joints, joints, {});
#pragma once

#include <string>
#include <vector>

#include "motion/motion.h"

namespace choreo {

struct MarkerJointRule {
  std::string joint;                             // BVH joint name, e.g. "LeftLeg"
  std::string parent;                            // "" for the root
  // [0]: the paper's 53-marker names, [1]: Plug-in-Gait names (one group serves both).
  std::vector<std::vector<std::string>> groups;
  std::string part;                              // for error messages: "the knees"
  bool upper_body = false;                       // dropped when the take has no upper-body marker
  bool optional = false;                         // a leaf dropped when its markers are absent
};

// The mapping, in skeleton order (parents first). Hip joints have an empty group list: they are
// computed from the pelvis markers (see marker_skeleton.cpp).
const std::vector<MarkerJointRule>& marker_joint_rules();

// A Motion of joint centres with a Skeleton (parents, rest offsets; no channels). A joint is
// invalid in a frame where one of its markers is. Throws (BadInput) "NAME: cannot build a
// skeleton: missing markers LKNI, RKNI (needed for the knees)" when required markers are absent.
Motion joints_from_markers(const Motion& markers, const std::string& name);

}  // namespace choreo

// BVH (Biovision hierarchy) reader: full hierarchy, End Sites, any channel order, translation
// channels on any joint, per-joint rotation orders, forward kinematics to world positions.
// Points are the joints in file order (End Sites only with ReadOptions::bvh_end_sites, placed
// after their joint in file order and named "<parent>_end").
//
//   Rotations: channels "Zrotation Xrotation Yrotation" mean local R = Rz·Rx·Ry (column vectors),
//     world = parent_world · T(translation) · R; each joint may use its own order.
//   Translation: a joint's Xposition/Yposition/Zposition channels replace its OFFSET on those
//     axes (axes without a channel keep the OFFSET), on any joint, not only the root.
//   fps = 1 / Frame Time, snapped to the nearest integer when within 0.05 % (0.0333333 → 30).
//   up: from the head above the feet (joints whose names hold "head"; "foot", "toe", "ankle" or
//     "heel"): the per-axis median of head minus feet over the frames when it points along +Y
//     or +Z (within ~45 degrees), else the same in the rest pose (all rotations zero), else
//     unknown: up_known = false with up = Y, the BVH convention.
//   unit is guessed from the rest-pose height (max - min along up with all rotations zero):
//     >= 500 mm, > 50 cm, 0.5..3 m, otherwise unknown.
//   Skeleton: parents, OFFSETs, and per point the channel names, rotation order ("ZXY") and
//     whether it has translation channels.
// Errors name "file:line" and what was expected (see tests/unit/bvh_test.cpp for each text);
// bytes of the file that are not printable are escaped in them ("\x00").
#pragma once

#include <string>
#include <string_view>

#include "motion/motion.h"
#include "motion/read_options.h"

namespace choreo {

Motion read_bvh(const std::string& path, const ReadOptions& options = {});
// `name` is used in error messages ("name:line: ...").
Motion parse_bvh(std::string_view text, const std::string& name, const ReadOptions& options = {});

}  // namespace choreo

// Which way a body faces: left/right point groups found by name (hips first, then shoulders,
// then any mirrored left/right names), and the per-frame yaw they imply, unwrapped over time.
#pragma once

#include <string>
#include <vector>

#include "motion/motion.h"

namespace choreo {

struct FacingGroups {
  std::vector<int> left;   // averaged for the body's left side
  std::vector<int> right;  // the mirrored points, same count
  std::string source;      // "hips", "shoulders", "mirrored names", or "" when none found
  bool found() const { return !left.empty() && left.size() == right.size(); }
};

// Hips: UpperLeg_L/UpperLeg_R (Bandai-Namco), lThigh/rThigh (CMU), LFWT+LBWT/RFWT+RBWT (Vicon
// 53), LeftUpLeg/RightUpLeg, LHip/RHip; shoulders: Shoulder_L/Shoulder_R, lShldr/rShldr,
// LFSH+LBSH/RFSH+RBSH, LeftShoulder/RightShoulder; else every pair of names that mirror each
// other (Left*/Right*, L*/R*, *_L/*_R, *.L/*.R, *L/*R, any case). Empty groups when none match.
FacingGroups find_facing_groups(const Motion& m);
// As find_facing_groups, but throws choreo::Error naming `what` and the expected point names.
FacingGroups require_facing_groups(const Motion& m, const std::string& what);

// Each point's mirror image by name (Left*/Right*, L*/R*, *_L/*_R ..., as above): out[i] is
// the point that plays i's part when the body is reflected left for right; i itself for a
// point on the midline or without a partner. Empty when no pair is found.
std::vector<int> mirror_partners(const Motion& m);

// Per frame, the yaw (radians about +up) of the facing direction relative to the fixed forward
// (axes.h: forward_angle). Facing = (mean(left) - mean(right)) × up, horizontal part; only valid
// samples count. A frame whose groups are missing or coincide holds the previous yaw. Unwrapped:
// consecutive yaws differ by at most π, so a dancer's turns accumulate.
std::vector<float> facing_yaws(const Motion& m, const std::vector<int>& left,
                               const std::vector<int>& right);

}  // namespace choreo

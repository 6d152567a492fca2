// Body regions: named groups of a take's points ("arms", "left-leg", "head" ...), resolved from
// its point names and, where it has one, its skeleton, so that a choreographer can say "vary only
// the arms" of any take: a BVH rig (Bandai-Namco's UpperArm_L, CMU's lShldr, Mixamo's LeftArm), a
// Vicon marker set (LELB, LWRA ...) or the paper's 15 unnamed points. Torch-free.
//
//   std::vector<int> arms = resolve_region(take, "arms");           // point indices, ascending
//   std::vector<int> mix = resolve_region(take, "left-arm,Head");   // groups and joint names
//
// Each point gets a part by its name (side prefixes and suffixes read first: Left*, L*, *_L, l*
// ...), and a point whose name says nothing inherits its parent's part in a skeleton:
//   arm    the upper arm outward (UpperArm, Arm, Shldr, Elbow, ForeArm, Wrist, Hand, fingers;
//          Vicon's shoulder, elbow, wrist and finger markers)
//   leg    the thigh outward (UpLeg, Thigh, Knee, Shin, Ankle, Foot, Toe, Heel)
//   head   the neck and the head (Neck, Head, eyes, jaw; head markers)
//   collar Shoulder / Collar / Clavicle joints of a rig (the bone the arm hangs from)
//   pelvis Hips, Root, Pelvis, hip joints, buttocks; pelvis markers (ASI, PSI, WT)
//   spine  Spine, Chest, Abdomen, Back; trunk markers (C7, T10, CLAV, STRN)
// and the groups are unions of parts: arms, left-arm, right-arm, legs, left-leg, right-leg, head,
// torso (collar, pelvis, spine), upper (arms, head, collar, spine), lower (legs, pelvis), all.
// A joint's own name selects it and, in a skeleton, every joint below it.
#pragma once

#include <string>
#include <vector>

#include "motion/motion.h"

namespace choreo {

// The group names in the order help texts list them.
const std::vector<std::string>& region_group_names();

// The groups that select at least one point of `take`, in region_group_names() order.
std::vector<std::string> regions_of(const Motion& take);

// The points a comma-separated list of groups and joint names selects (their union), ascending.
// Throws choreo::Error (BadArgument) for an empty list, or an entry that is neither a group this
// take has nor one of its point names: "unknown body region or joint 'wings': this take has the
// groups arms, left-arm, ... or any of its 43 joint names (e.g. 'hip', 'abdomen')".
std::vector<int> resolve_region(const Motion& take, const std::string& spec);

// One leg of a skeleton, as joint indices: the hip joint (the top of the leg: UpperLeg_L,
// lThigh, LeftUpLeg), the knee, the ankle and, where the rig has one, the toe (-1 otherwise).
// What foot contacts, clean_feet's two-bone IK and the physical foot-contact score work on.
struct LegChain {
  int hip = -1, knee = -1, ankle = -1, toe = -1;
  std::string side;  // "left", "right", or "" when the names do not say
};

// Per point of `skeleton`, whether it is `joint` or hangs below it (any order of parents).
std::vector<char> subtree_of(const Skeleton& skeleton, int joint);

// The legs of `take`: for every point of the legs group whose parent is not a leg point, the
// chain down from it (at each joint the child with the most joints below it), when it is at
// least three joints long; left first, then right, then unsided. Empty for a take without a
// skeleton or without named legs (markers, the paper's 15 points).
std::vector<LegChain> leg_chains(const Motion& take);

}  // namespace choreo

// One frame of a stream as a receiver wants it: positions in the receiver's unit, up axis and
// handedness, and, for models trained on a skeleton (BVH), each joint's world rotation as a
// quaternion. Built by the generating thread so the sending thread only formats messages.
#pragma once

#include <string>
#include <vector>

#include "motion/motion.h"

namespace choreo {

struct ReceiverConvention {
  Unit unit = Unit::Metre;
  UpAxis up = UpAxis::Y;
  // Unity (and so VMC) is left-handed: x is mirrored, and each rotation with it.
  bool left_handed = false;
};

// What does not change from frame to frame: joint names and the hierarchy.
struct LiveBody {
  std::vector<std::string> names;
  std::vector<int> parents;  // empty when the model has no skeleton (markers)
  bool has_rotations() const { return !parents.empty(); }
};
LiveBody live_body(const Motion& like);

struct LiveFrame {
  std::vector<float> positions;  // (J, 3) in the receiver's convention
  // (J, 4) w, x, y, z: the rotation taking each joint from its rest pose (the skeleton's
  // offsets) to this frame, in the receiver's axes; empty without a skeleton.
  std::vector<float> rotations;
};

// Frame `frame` of `take` (in take.unit; Unknown is taken as metres) for `to`. The rotation of
// a joint with two or more children is the best fit of its rest offsets onto the children
// (Kabsch), with one child the shortest swing (no twist is observable), a leaf takes its
// parent's.
LiveFrame make_live_frame(const Motion& take, int frame, const ReceiverConvention& to);

// The way back, for a performer's pose stream: the positions of a frame received in `from`
// (the sender's convention) in `like`'s unit and up axis (Unknown: metres), (J, 3) into `out`.
void room_positions(const LiveFrame& frame, const ReceiverConvention& from, const Motion& like,
                    float* out);

// Linear between two frames, w in [0, 1] (positions lerped, quaternions nlerped on the short
// way): a stream faster than the model's fps is filled in between generated frames.
LiveFrame blend_live_frames(const LiveFrame& a, const LiveFrame& b, float w);

}  // namespace choreo

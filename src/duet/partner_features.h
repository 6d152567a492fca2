// What the duet partner model reads and writes, frame by frame: the given dancer's pose turned
// to face forward on his own centre, with how he travels and turns; and the partner's pose in
// her own frame, with where she stands and which way she faces in his. Keeping the partner's
// placement relative to the given dancer is what lets a model learn "she stays an arm's length
// in front of him, facing him" from 12 couples, whatever the room. Torch-free: the trainer and
// generation (models/partner_model.h) share it, and the tests check its inverse exactly.
#pragma once

#include <string>
#include <vector>

#include "motion/motion.h"
#include "preprocess/body.h"

namespace choreo {

// One dancer, per frame: the pose with the hips' centre at the origin (horizontally) and the
// facing turned to forward (axes.h: forward_angle), and where that centre and facing were.
struct DancerFrames {
  int frames = 0, points = 0;
  float fps = 30.0f;
  UpAxis up = UpAxis::Y;
  std::vector<float> pose;     // frames × points × 3
  std::vector<float> ca, cb;   // the centre in the rotation plane (axes.h: rotation_plane)
  std::vector<float> yaw;      // radians, unwrapped (preprocess/facing.h)
};
// Throws choreo::Error naming `what` when the take has nothing to face by.
DancerFrames dancer_frames(const Motion& take, const std::string& what);

// Per frame of the given dancer: the pose (points × 3), then his travel speed forward and to his
// left and his turning rate (units/s, rad/s), then the role: +1 when the partner asked for is the
// follower, -1 when she is the lead.
int condition_dims(int points);
std::vector<float> condition_features(const DancerFrames& given, float role);

// Per frame of the partner: her pose in her own frame (points × 3), then her centre in the given
// dancer's frame (forward, left) and her facing relative to his as (cos, sin).
int partner_dims(int points);
std::vector<float> partner_targets(const DancerFrames& given, const DancerFrames& partner);

// The partner in the room: `outputs` (given.frames × partner_dims) placed by the given dancer's
// frames, shaped like `like` (names, skeleton, edges, up, unit; fps from `given`). Each frame's
// pose is put onto `body` first when it is not empty (bone lengths and joint ranges).
Motion place_partner(const DancerFrames& given, const float* outputs, const Motion& like,
                     const BodyModel& body);

// The left-right mirror image of a take (the first horizontal axis negated, each point trading
// places with its mirror partner by name; preprocess/facing.h): an augmentation that doubles 12
// couples. A take without left/right names comes back negated only.
Motion mirror_take(const Motion& take);

}  // namespace choreo

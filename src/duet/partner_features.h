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
#include "preprocess/facing.h"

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
// Throws choreo::Error naming `what` when the take has nothing to face by. The second form
// takes facing groups found before (a live stream finds them once).
DancerFrames dancer_frames(const Motion& take, const std::string& what);
DancerFrames dancer_frames(const Motion& take, const FacingGroups& groups);

// Per frame of the given dancer: the pose (points × 3), then his travel speed forward and to his
// left and his turning rate (units/s, rad/s), then the role: +1 when the partner asked for is the
// follower, -1 when she is the lead.
int condition_dims(int points);
std::vector<float> condition_features(const DancerFrames& given, float role);

// Per frame of the partner: her pose in her own frame (points × 3), then where she stands in the
// given dancer's frame (forward, left), her facing relative to his as (cos, sin), and her own
// travel and turn as condition_features gives his (forward, left, turn: units/s, rad/s).
int partner_dims(int points);
std::vector<float> partner_targets(const DancerFrames& given, const DancerFrames& partner);

// How the partner's outputs become her place on the floor, frame after frame. Her centre and
// facing go by her own steps and turns (smooth, as a dancer travels), and are drawn towards the
// place the model says she stands in his frame (anchored: she never drifts off) with time
// constant `settle_seconds`: a place given in his frame alone would swing her round him at
// every quick turn of his hips, twice as fast as real followers travel. Her torso is then kept
// at least `min_torso` from his (horizontally; 0: not kept), as bodies do not pass through
// each other.
struct PlacementOptions {
  float settle_seconds = 0.1f;
  float min_torso = 0.0f;
  std::vector<int> given_torso, partner_torso;  // points averaged for each torso's centre
};

class PartnerPlacer {
 public:
  // `like`: the partner's shape; `body`: put each pose on it first (empty: as it comes).
  PartnerPlacer(const Motion& like, const BodyModel& body, PlacementOptions options);
  // Frame f of the given dancer and the partner's output row for it -> her points × 3 in the
  // room, into `out`. Frames must come in order (the placer carries her place forward).
  void place(const DancerFrames& given, int f, const float* row, float* out);

 private:
  Motion like_;
  BodyModel body_;
  PlacementOptions options_;
  bool started_ = false;
  double ca_ = 0, cb_ = 0, yaw_ = 0;
  std::vector<float> frame_;
};

// The partner in the room: `outputs` (given.frames × partner_dims) through one PartnerPlacer,
// shaped like `like` (names, skeleton, edges, up, unit; fps from `given`).
Motion place_partner(const DancerFrames& given, const float* outputs, const Motion& like,
                     const BodyModel& body, const PlacementOptions& options = {});

// The left-right mirror image of a take (the first horizontal axis negated, each point trading
// places with its mirror partner by name; preprocess/facing.h): an augmentation that doubles 12
// couples. A take without left/right names comes back negated only.
Motion mirror_take(const Motion& take);

}  // namespace choreo

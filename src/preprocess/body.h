// The dancer's body as a fixed tree of bone lengths, fitted once on the training data and stored
// in every model file, so that generated frames can be put back onto it: each bone keeps the
// direction the model gave it and gets the dancer's own length. A network that proposes free
// point positions otherwise stretches limbs a little more with every frame it feeds itself.
// Torch-free; works on canonical frames (the pipeline's one global scale keeps length ratios).
//
//   BodyModel body = fit_body(canonical.data(), rows, like, static_points);  // at training
//   project_onto_body(body, frame);      // (points*3) one generated frame, in place
//   nlohmann::json j = body.to_json();   // meta["body"] of the model file
//
// Which bones: the skeleton's bones when the take has one (BVH), else the single-point edges of
// the stick figure (C3D, the paper's JSON). A bone is kept only when its length barely varies in
// the training data (spread <= max_spread): rigid bones of a BVH always, markers on the same
// limb usually, markers across a bending joint never. Bones touching a static point (Bandai's
// joint_Root at the origin) are left out. The kept bones form a forest, walked root first.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <vector>

#include "motion/motion.h"

namespace choreo {

struct BodyBone {
  int parent = 0;       // point index, placed before `child` in the walk
  int child = 0;
  float length = 0.0f;  // median over the training frames, canonical units
};

struct BodyModel {
  std::vector<BodyBone> bones;  // root first: every parent is a root or an earlier child
  bool empty() const { return bones.empty(); }
  nlohmann::json to_json() const;
  // Throws choreo::Error for a malformed list or a point index outside [0, points).
  static BodyModel from_json(const nlohmann::json& j, int points);
};

// rows x (points*3) canonical frames of the training takes; `like` gives skeleton or edges.
BodyModel fit_body(const float* frames, long long rows, const Motion& like,
                   const std::vector<int>& static_points, double max_spread = 0.05);

// One frame (points*3 floats) in place: bone by bone from the roots, child = parent + length ·
// direction(child - parent) with the directions of the frame as it came in. A zero-length
// direction keeps the bone's previous offset direction along the first axis.
void project_onto_body(const BodyModel& body, float* frame);

// Largest |length / fitted - 1| over the bones of one frame: 0 for a frame on the body.
double body_length_error(const BodyModel& body, const float* frame);

}  // namespace choreo

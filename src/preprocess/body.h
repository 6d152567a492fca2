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
//
// Joints, for an RNN that feeds itself its own frames and otherwise bends its collars, neck and
// spine further than the dancer ever does, frame after frame (fixed lengths leave every direction
// free; docs/benchmarks.md, "Joint angles"):
//   bends  the range of the angle between a bone and its parent bone (0.1-99.9 % of the training
//          frames); a bone from a root point is measured against straight down, so that the
//          figure leans no further than the dancer did;
//   stars  the bones that leave one point at fixed angles to each other (a BVH joint's children:
//          the chest's neck and collars, the hips' spine and legs) turn together as one rigid
//          piece, fitted to the generated directions (Horn's quaternion method), with every bone
//          further out that keeps fixed angles to them (CMU's collar-to-shoulder and
//          buttock-to-thigh offsets: a bend alone keeps their angle to the parent bone but lets
//          them swing round it, and the arm or leg with them; such a star is fitted to where its
//          bones end, each weighing its length squared).
#pragma once

#include <array>
#include <nlohmann/json_fwd.hpp>
#include <vector>

#include "motion/motion.h"

namespace choreo {

struct BodyBone {
  int parent = 0;       // point index, placed before `child` in the walk
  int child = 0;
  float length = 0.0f;  // median over the training frames, canonical units
};

// The angle at bones[bone].parent between bones[bone] and its parent bone (other), or, for a
// bone from a root point (other = -1), straight down.
struct BodyBend {
  int bone = 0;        // index into BodyModel::bones
  int other = -1;      // index into BodyModel::bones, < bone; -1: straight down
  float low = 0.0f;    // radians, 0..pi
  float high = 0.0f;
};

// Bones that leave one point at fixed angles to each other, and the bones further out that keep
// fixed angles to them (each leaving the far end of an earlier bone of the star): one rigid
// piece. `rest` holds their directions in one training frame (any rotation of the set is the
// same star).
struct BodyStar {
  int point = 0;
  std::vector<int> bones;                 // indices into BodyModel::bones, ascending, >= 2
  std::vector<std::array<float, 3>> rest;  // unit directions, one per bone
};

struct BodyModel {
  std::vector<BodyBone> bones;  // root first: every parent is a root or an earlier child
  // The joints; none (up -1, both empty) in a model file of choreo <= 0.3.
  int up = -1;                   // coordinate index of the up axis, for the bends of root bones
  std::vector<BodyBend> bends;   // sorted by bone
  std::vector<BodyStar> stars;   // sorted by their first bone
  bool empty() const { return bones.empty(); }
  bool has_joints() const { return !bends.empty() || !stars.empty(); }
  nlohmann::json to_json() const;         // the bones: [[parent, child, length], ...]
  // {"up": 1, "bends": [[bone, other, low, high], ...], "stars": [[point, [bones], [[x, y, z],
  // ...]], ...]}
  nlohmann::json joints_to_json() const;
  // Throws choreo::Error for a malformed list or a point index outside [0, points).
  static BodyModel from_json(const nlohmann::json& j, int points);
  // Throws choreo::Error for a malformed object: a bend of a bone against one that is not its
  // parent bone, a star whose bones do not all leave its point. Call after from_json.
  void read_joints(const nlohmann::json& j);
};

// rows x (points*3) canonical frames of the training takes; `like` gives skeleton or edges.
// Fits the bones, then the joints: bends (the `joint_quantile` and 1 - `joint_quantile`
// quantiles of each angle; root bones against -`up`, up < 0: none) and stars (the largest set of
// sibling bones whose angles vary by less than 3 degrees, then the bones further out whose angles to the star's bones
// vary by less than 3 degrees).
BodyModel fit_body(const float* frames, long long rows, const Motion& like,
                   const std::vector<int>& static_points, int up = -1, double max_spread = 0.05,
                   double joint_quantile = 0.001);

// One frame (points*3 floats) in place: bone by bone from the roots, child = parent + length ·
// direction(child - parent) with the directions of the frame as it came in. A zero-length
// direction keeps the bone's previous offset direction along the first axis. With
// limit_joints, the bones leaving each point are first fitted as their star (when they form
// one; its bones further out take their fitted directions when the walk reaches them), then turned, the star as a whole, until every bend lies within its range widened by
// kBendMargin; a bend whose range reaches within kBendPole of 0 or 180 degrees is left open at
// that end (a straight knee is as good as one 2 degrees short of straight, and near the pole
// the plane to turn in is noise: the limb would flip from side to side).
void project_onto_body(const BodyModel& body, float* frame, bool limit_joints = false);
inline constexpr double kBendMargin = 5.0 * 3.14159265358979323846 / 180.0;
inline constexpr double kBendPole = 10.0 * 3.14159265358979323846 / 180.0;

// Largest angle in radians by which a bend of the frame lies outside its stored range: 0
// inside.
double body_joint_error(const BodyModel& body, const float* frame);
// Largest angle in radians between a star's bone in the frame and the same bone of the star
// fitted to it: 0 when every star is rigid as in the training frames.
double body_star_error(const BodyModel& body, const float* frame);

// Largest |length / fitted - 1| over the bones of one frame: 0 for a frame on the body.
double body_length_error(const BodyModel& body, const float* frame);

}  // namespace choreo

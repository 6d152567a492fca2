// The paper's preprocessing as one fitted, stored, invertible pipeline: Motion (in the room) →
// a flat (frames, points*3) float array the models train on, and back. Fitted once on the
// training takes; its state goes into every model file so generated motion can be put back into
// the room.
//
//   PipelineState st = fit_pipeline(takes, options);       // scale etc. from the training data
//   Prepared p = apply_pipeline(st, take);                 // (T, P*3), plus per-frame transforms
//   Motion back = invert_pipeline(st, p.data.data(), p.frames, &p.transforms, take);
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "motion/motion.h"
#include "preprocess/canonical.h"

namespace choreo {

struct PipelineOptions {
  bool center = true;               // subtract each frame's mean horizontal position
  bool remove_orientation = false;  // rotate each frame about the vertical so the body faces +forward
  bool normalize = true;            // one global scale + shift into the unit cube
  bool fill_gaps = true;            // masked samples are filled (linear) before anything else
};

// FrameTransform (what was removed from one frame: horizontal offset and yaw) lives in
// preprocess/canonical.h with the single steps this pipeline chains.

struct PipelineState {
  PipelineOptions options;
  UpAxis up = UpAxis::Y;
  Unit unit = Unit::Unknown;
  int points = 0;
  // canonical = (R(-yaw) (p - h) - shift) * scale for a room point p of a frame with transform
  // (h, yaw): fill gaps, centre, turn to face forward, then scale into [-0.5, 0.5]^3.
  double scale = 1.0;
  Vec3 shift{0.0f, 0.0f, 0.0f};
  std::vector<int> facing_left;        // points averaged for the left side (hips or shoulders)
  std::vector<int> facing_right;       // ... and the right side; empty: orientation not removable
  // Points that do not move in the room in (at least 90% of) the training takes, e.g.
  // Bandai-Namco's `joint_Root` at the origin while `Hips` carries the travel. They carry
  // nothing about the body, but left in they would drag the per-frame centre and blow up the
  // unit-cube scale, so they are left out of both, are 0 in canonical data, and are put back
  // at their resting place.
  std::vector<int> static_points;
  std::vector<Vec3> static_positions;

  nlohmann::json to_json() const;
  static PipelineState from_json(const nlohmann::json& j);  // throws choreo::Error on bad keys
};

struct Prepared {
  int frames = 0;
  int dims = 0;                           // points * 3
  std::vector<float> data;                // frames * dims, canonical coordinates
  std::vector<FrameTransform> transforms; // one per frame
};

// Fits scale/shift on the given takes (all must have the same points) after centring and
// orientation removal. Throws choreo::Error when takes disagree or are empty.
PipelineState fit_pipeline(const std::vector<Motion>& takes, const PipelineOptions& options);

Prepared apply_pipeline(const PipelineState& state, const Motion& take);

// Back into the room. `transforms` may be null (the take is left at the origin, facing forward)
// or shorter than `frames` (the last transform is held). `like` gives names, edges, skeleton,
// fps, up axis and unit for the result.
Motion invert_pipeline(const PipelineState& state, const float* data, int frames,
                       const std::vector<FrameTransform>* transforms, const Motion& like);

}  // namespace choreo

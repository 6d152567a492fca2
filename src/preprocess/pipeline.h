// The paper's preprocessing as one fitted, stored, invertible pipeline: Motion (in the room) →
// a flat (frames, points*3) float array the models train on, and back. Fitted once on the
// training takes; its state goes into every model file so generated motion can be put back into
// the room.
//
//   PipelineState st = fit_pipeline(takes, options);       // scale etc. from the training data
//   Prepared p = apply_pipeline(st, take);                 // (T, P*3), plus per-frame transforms
//   Motion back = invert_pipeline(st, p.data.data(), p.frames, &p.transforms, take);
#pragma once

#include <array>
#include <deque>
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

// The travel an RNN learns beside the centred pose (LstmMdnOptions::travel_velocity) is that of
// one point, stored in the model (ModelMeta::travel_point): the frames' centre, -1, for every
// model choreo trains. The point that travels most smoothly in the training takes (salsa's
// abdomen, Bandai-Namco's head: the centre jumps with each swing of the arms) did worse: salsa
// fid_k 2.6-4.4x real at training seeds 1-3 against 1.2-2.1x (docs/benchmarks.md, "The dancer
// travels").
//
// How far `point` moved in the room from each frame to the next, in canonical units along the
// two horizontal axes; the first frame repeats the second's (0 for a lone frame). (frames, 2).
// frames: (frames, points*3) canonical, as apply_pipeline gave them with `transforms`; they
// keep their facing (yaw 0), so the step is the room's own. point -1: the frames' centre.
std::vector<float> travel_steps(const PipelineState& state,
                                const std::vector<FrameTransform>& transforms,
                                const float* frames, int point);

// The inverse, for generated frames: where frames stand whose `point` walks on by their steps
// ((frames, 2) as travel_steps gives them) from where it stood in the frame before, facing as
// that frame does, one call after another.
class TravelWalk {
 public:
  // `from`: the transform of the frame before the first walked one; `from_frame` its canonical
  // frame (points*3 floats; may be null for point -1).
  TravelWalk(const PipelineState& state, const FrameTransform& from, const float* from_frame,
             int point);
  // frames: (count, points*3) canonical, the walked frames themselves; steps (count, 2).
  std::vector<FrameTransform> walk(const float* frames, const float* steps, int count);
  // Takes back the last `frames` frames walked (a stream that drops frames it queued); false,
  // changing nothing, for more than the last kHistory.
  bool rewind(int frames);
  static constexpr size_t kHistory = 512;

 private:
  int points_ = 0, point_ = -1;
  std::array<int, 2> axes_{0, 2};
  float scale_ = 1.0f;
  float yaw_ = 0.0f;
  std::array<double, 2> at_{0, 0};        // where the point stands in the room, source units
  std::deque<std::array<double, 2>> before_;  // where it stood before each of the last frames
};

// A travelling RNN's proposed steps, kept sane before they are kept and fed back. No step is
// longer than the dancer's longest (ModelMeta::travel_max_step): an untrained or unlucky
// network proposes steps of a metre a frame. And each step loses its slow part: the network's
// steps carry a small bias that centred frames cannot correct; summed over a minute it carried
// the salsa figure 35-65 m the same way in every take, and fed back it told the network it was
// running (Bandai-Namco's figures bent over: fid_k 6.6x real). So the steps' mean over about
// `seconds` (exponentially weighted) is taken off: a take travels to and fro and across the
// floor as the dancer does, but no longer drifts off. seconds 0 keeps the drift; max_length 0
// keeps every length.
class StepFilter {
 public:
  StepFilter(double seconds, double fps, float max_length);
  void keep(float* step);  // one frame's two steps, in place

 private:
  float keep_ = 0.0f;  // the mean's weight on its past: exp(-1 / (seconds * fps))
  float max_length_ = 0.0f;
  std::array<float, 2> mean_{0, 0};
};

// What a travelling RNN (LstmMdnOptions::travel_velocity) reads and proposes: each row of
// `frames` (rows, cols) followed by its centre step times `gain`, (rows, cols + 2).
std::vector<float> with_steps(const float* frames, long long rows, int cols, const float* steps,
                              float gain);

}  // namespace choreo

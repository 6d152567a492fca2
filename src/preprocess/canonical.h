// Moving motion to a canonical place in the room, one step at a time: centring each frame
// horizontally, turning each frame to face a fixed direction, and scaling into the unit cube.
// Each step returns what it removed so it can be undone (place_frames, NormalizeFit::invert);
// pipeline.h chains them for training.
#pragma once

#include <vector>

#include "motion/motion.h"

namespace choreo {

// How one frame was moved to the canonical place: horizontal offset subtracted (in the source
// unit, along the two horizontal axes in x, y, z order with the up axis skipped) and the yaw
// (radians about the up axis) that was removed. canonical = R(-yaw) (p - h).
struct FrameTransform {
  float h0 = 0.0f;
  float h1 = 0.0f;
  float yaw = 0.0f;
};

// Subtracts from every point of each frame the mean horizontal position of that frame's valid
// points (the vertical is left alone); returns the offsets (yaw 0).
std::vector<FrameTransform> center_frames(Motion& m);

// Centres each frame (as center_frames) and rotates it about the vertical through the new origin
// by -yaw (facing.h: facing_yaws), so the body faces the fixed forward direction in every frame.
// Throws choreo::Error naming the expected point names when no left/right points are found.
std::vector<FrameTransform> remove_orientation(Motion& m);

// Rotates frame f about the vertical through the origin by -yaws[f].
void rotate_frames(Motion& m, const std::vector<float>& yaws);

// The inverse of the transforms above, on flat (frames, points*3) data: rotate by +yaw, then add
// the offset. Frames beyond transforms.size() hold its last entry; empty transforms do nothing.
void place_frames(float* data, int frames, int points, UpAxis up,
                  const std::vector<FrameTransform>& transforms);

// canonical = (p - shift) * scale, which puts every fitted point inside [-0.5, 0.5]^3.
struct NormalizeFit {
  double scale = 1.0;
  Vec3 shift{0.0f, 0.0f, 0.0f};
  void apply(float* xyz, size_t count) const;   // `count` xyz triples in place
  void invert(float* xyz, size_t count) const;  // p = canonical / scale + shift
};

// Fits the unit-cube scaling over the valid samples of all takes. By default shift is the
// centre of the bounding box and 1/scale its longest side. With `keep_horizontal_origin` (data
// already centred per frame) the horizontal shift stays 0 and 1/scale = 2 * max(largest
// horizontal radius, half the vertical extent), so any rotation about the up axis (augmentation)
// also stays inside the cube. A take with no extent gets scale 1.
NormalizeFit fit_unit_cube(const std::vector<Motion>& takes, bool keep_horizontal_origin = false);

// Fits (bounding box) and applies the unit-cube scaling to `m`, skeleton offsets included
// (scaled, not shifted); the unit becomes Unknown since it no longer is one.
NormalizeFit normalize_to_unit_cube(Motion& m);

}  // namespace choreo

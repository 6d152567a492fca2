// BVH text writer: a hierarchy with OFFSETs, per-joint CHANNELS (optional Xposition Yposition
// Zposition, then three rotations in the joint's order), End Sites on leaves, and one MOTION
// line per frame. The hierarchy and channel values come from bvh_export.h's fit; this file only
// owns the text format that choreo's reader (motion/bvh.h) and Blender's importer accept.
//
//   BvhTake take = ...;            // joints (parents before children), frames × channels values
//   std::string text = format_bvh(take);
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace choreo {

struct BvhJoint {
  std::string name;                     // written as is; must hold no whitespace
  int parent = -1;                      // index into BvhTake::joints, < own index; -1 for roots
  std::array<double, 3> offset{};       // OFFSET, in the output unit
  std::string rotation_order = "ZXY";   // Zrotation Xrotation Yrotation
  bool translation = false;             // Xposition Yposition Zposition before the rotations
  std::array<double, 3> end_site{};     // End Site OFFSET, written for joints without children
};

struct BvhTake {
  std::vector<BvhJoint> joints;
  int frames = 0;
  double frame_time = 1.0 / 30.0;  // seconds
  // frames × channel_count(), channels per joint in joint-index order: the 3 positions (when
  // present, output unit) then the 3 rotations (degrees) in rotation_order.
  std::vector<double> values;
};

int channel_count(const BvhTake& take);
// Offset of joint `joint`'s first channel within one frame's values.
std::vector<int> channel_offsets(const BvhTake& take);

// The whole file. Joints are written depth-first from each root (the order a reader assigns
// point indices in), and each frame's values follow that same order. Throws (BadArgument) for
// a joint name with whitespace or braces, a bad rotation order, a parent after its child, or a
// non-finite value (which would make an unreadable file).
std::string format_bvh(const BvhTake& take);
// Depth-first order of the joints as format_bvh writes them.
std::vector<int> bvh_write_order(const BvhTake& take);

}  // namespace choreo

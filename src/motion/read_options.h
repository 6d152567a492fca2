// How takes are read: the options only some formats look at (the others ignore them). Its own
// header so that each format's reader (bvh.h, c3d.h, npy.h, json_io.h, csv.h) needs no more
// than this from motion/io.h.
#pragma once

#include <string>

namespace choreo {

struct ReadOptions {
  // NPY: "auto" guesses from the shape and the other dims, "frames-points-xyz" (T, P, C) or
  // "points-frames-xyz" (P, T, C, the paper's layout).
  std::string npy_layout = "auto";
  // NPY/CSV: how many leading channels per point are xyz; extra channels are ignored.
  int channels = 3;
  float fps = 0.0f;            // NPY/CSV carry no frame rate: 0 means the format's default
  bool bvh_end_sites = false;  // BVH: also emit End Site positions as points
  // C3D: also read model outputs stored as points (the labels POINT:ANGLES, FORCES, MOMENTS,
  // POWERS, SCALARS and REACTIONS list); by default only markers are read.
  bool c3d_model_outputs = false;
  bool apply_presets = true;  // attach the built-in edges when names/count match a preset
};

}  // namespace choreo

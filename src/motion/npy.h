// NPY (NumPy array files): format versions 1-3, float32/float64, little/big endian, C and
// Fortran order; layouts (frames, points, C) and the paper's (points, frames, C) with channels
// beyond xyz ignored. Also a generic float32 array writer used for trajectories.
//
// Shapes read (C = channels per point; the first 3 are x, y, z, the rest are dropped):
//   (frames, points, C) or (points, frames, C) with C >= ReadOptions::channels (default 3);
//   (frames, points*C) with C = ReadOptions::channels.
// ReadOptions::npy_layout picks the order of the first two dims of a 3-D array; "auto" takes a
// dim equal to 53 or 15 (the built-in presets; dims[1] first) as the points, otherwise assumes
// (frames, points, C) when dims[0] >= dims[1] (takes are longer than marker sets). When
// dims[0] < dims[1] it is (points, frames, C) unless the data clearly says dims[0] is time: a
// short take with many points, whose second differences over frames are at most half those over
// points (motion is smooth in time, markers are not smooth across each other). Any NaN among a sample's xyz marks the sample invalid
// and sets its position to 0. NPY stores no frame rate: fps = ReadOptions::fps, or 30 when 0
// (the paper's own recordings are 35 fps: pass --fps 35 for them). Up axis Y, unit unknown.
// The writer stores gaps as NaN so that the mask survives a round trip.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "motion/motion.h"
#include "motion/read_options.h"

namespace choreo {

Motion read_npy(const std::string& path, const ReadOptions& options = {});
Motion parse_npy(std::string_view bytes, const std::string& name, const ReadOptions& options = {});

// Writes (frames, points, 3) float32, little endian, C order, format 1.0.
void write_npy(const std::string& path, const Motion& motion);
std::string encode_npy(const Motion& motion);

// Any numeric array NPY readers meet (float32/float64/int16/int32, either byte order, C or
// Fortran order) as C-ordered floats: latent paths and other plain arrays. Throws naming `name`
// and the byte, with the same messages as parse_npy.
struct NpyArray {
  std::vector<size_t> shape;
  std::vector<float> data;  // C order
};
NpyArray parse_npy_array(std::string_view bytes, const std::string& name);

// Any float32 array of the given shape, C order.
std::string encode_npy_array(const std::vector<float>& data, const std::vector<size_t>& shape);
void write_npy_array(const std::string& path, const std::vector<float>& data,
                     const std::vector<size_t>& shape);

}  // namespace choreo

// Augmentation on canonical (frames, points*3) data: a random rotation θ ∈ [0, 2π) about the
// vertical axis, and a random horizontal offset.
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include "motion/motion.h"

namespace choreo {

// Rotates `frames` rows of `points` xyz triples in place about the up axis through the origin,
// right-handed about +up (Y-up: z turns toward x; Z-up: x turns toward y).
void rotate_about_up(float* data, int frames, int points, UpAxis up, float theta);
// Adds (d0, d1) to the two horizontal coordinates of every point.
void offset_horizontal(float* data, int frames, int points, UpAxis up, float d0, float d1);

// θ uniform in [0, 2π) drawn from `rng` (the paper's rotation augmentation).
float random_angle(std::mt19937& rng);
// Draws θ with random_angle, rotates the data by it and returns it.
float random_rotate_about_up(float* data, int frames, int points, UpAxis up, std::mt19937& rng);
// Draws (d0, d1) uniform in [0, max_offset) (the paper: [0, 1]), offsets the data, returns them.
std::array<float, 2> random_offset_horizontal(float* data, int frames, int points, UpAxis up,
                                              float max_offset, std::mt19937& rng);

}  // namespace choreo

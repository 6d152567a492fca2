#include "preprocess/augment.h"

#include <cmath>

#include "preprocess/axes.h"

namespace choreo {

void rotate_about_up(float* data, int frames, int points, UpAxis up, float theta) {
  const double c = std::cos(double(theta)), s = std::sin(double(theta));
  const size_t n = size_t(frames) * points;
  for (size_t i = 0; i < n; ++i) rotate_point_about_up(data + 3 * i, up, c, s);
}

void offset_horizontal(float* data, int frames, int points, UpAxis up, float d0, float d1) {
  const auto [h0, h1] = horizontal_axes(up);
  const size_t n = size_t(frames) * points;
  for (size_t i = 0; i < n; ++i) {
    data[3 * i + h0] += d0;
    data[3 * i + h1] += d1;
  }
}

float random_angle(std::mt19937& rng) {
  const float two_pi = float(2 * M_PI);
  float theta = std::uniform_real_distribution<float>(0.0f, two_pi)(rng);
  // The float distribution may round up to its upper bound; keep the interval half-open.
  return theta >= two_pi ? 0.0f : theta;
}

float random_rotate_about_up(float* data, int frames, int points, UpAxis up, std::mt19937& rng) {
  const float theta = random_angle(rng);
  rotate_about_up(data, frames, points, up, theta);
  return theta;
}

std::array<float, 2> random_offset_horizontal(float* data, int frames, int points, UpAxis up,
                                              float max_offset, std::mt19937& rng) {
  std::uniform_real_distribution<float> dist(0.0f, max_offset);
  const std::array<float, 2> d{dist(rng), dist(rng)};
  offset_horizontal(data, frames, points, up, d[0], d[1]);
  return d;
}

}  // namespace choreo

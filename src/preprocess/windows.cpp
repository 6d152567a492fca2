#include "preprocess/windows.h"

#include <fmt/format.h>

#include <cmath>
#include <string>

#include "motion/error.h"

namespace choreo {

int split_frame(int frames, double val_fraction) {
  return int(std::lround(frames * (1.0 - val_fraction)));
}

WindowSplit split_windows(const std::vector<int>& frames_per_take, int length, int stride,
                          double val_fraction) {
  if (length < 1)
    throw_bad_argument("window length must be at least 1, got " + std::to_string(length));
  if (stride < 1)
    throw_bad_argument("window stride must be at least 1, got " + std::to_string(stride));
  if (!(val_fraction >= 0 && val_fraction < 1))
    throw_bad_argument("validation fraction must be in [0, 1), got " +
                       fmt::format("{}", val_fraction));
  WindowSplit out;
  for (int t = 0; t < int(frames_per_take.size()); ++t) {
    const int frames = frames_per_take[t];
    const int split = split_frame(frames, val_fraction);
    for (int s = 0; s + length <= split; s += stride) out.train.push_back({t, s});
    for (int s = split; s + length <= frames; s += stride) out.validation.push_back({t, s});
  }
  return out;
}

}  // namespace choreo

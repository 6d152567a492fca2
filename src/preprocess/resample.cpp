#include "preprocess/resample.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "motion/error.h"

namespace choreo {

Motion resample(const Motion& m, float fps) {
  if (!(fps > 0) || !std::isfinite(fps))
    throw_bad_argument("resample: the target frame rate must be positive, got " +
                       fmt::format("{}", fps));
  if (!(m.fps > 0)) throw_bad_argument("resample: the source frame rate must be positive");
  Motion out = m;
  out.fps = fps;
  const double ratio = double(m.fps) / fps;  // source frames per output frame
  out.frames = m.frames == 0 ? 0 : int(std::floor((m.frames - 1) / ratio + 1e-9)) + 1;
  out.positions.assign(size_t(out.frames) * m.points * 3, 0.0f);
  out.valid.clear();
  for (int k = 0; k < out.frames; ++k) {
    const double u = k * ratio;
    const int i0 = std::min(int(std::floor(u + 1e-9)), m.frames - 1);
    const int i1 = std::min(i0 + 1, m.frames - 1);
    const double w = std::clamp(u - i0, 0.0, 1.0);
    const bool exact = w < 1e-6;
    for (int p = 0; p < m.points; ++p) {
      const float* a = m.at(i0, p);
      const float* b = m.at(i1, p);
      float* o = out.at(k, p);
      for (int c = 0; c < 3; ++c) o[c] = exact ? a[c] : float((1 - w) * a[c] + w * b[c]);
      if (!m.is_valid(i0, p) || (!exact && !m.is_valid(i1, p))) out.set_valid(k, p, false);
    }
  }
  return out;
}

}  // namespace choreo

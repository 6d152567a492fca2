// A strip of stick figures as one SVG file: one row per take, `columns` frames evenly spaced in
// time, all drawn at one scale from the front (the first horizontal axis across, up upward), so
// that a reader sees at a glance whether a generated figure keeps its body, moves, or freezes.
// Torch-free; `choreo render --strip OUT.svg` writes it.
//
//   std::string svg = render_strip_svg({{"real", real}, {"rnn", generated}}, {});
#pragma once

#include <string>
#include <vector>

#include "motion/motion.h"

namespace choreo {

struct StripRow {
  std::string label;
  Motion take;
};

struct StripOptions {
  int columns = 8;           // frames drawn per row, from the first to the last
  double seconds = 0.0;      // > 0: draw only the first this many seconds of each take
  int cell_pixels = 110;     // width and height of one figure's cell
};

// Throws choreo::Error (BadArgument) for no rows, a row without frames, or columns < 1.
std::string render_strip_svg(const std::vector<StripRow>& rows, const StripOptions& options);

}  // namespace choreo

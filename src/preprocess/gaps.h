// Filling the gaps of marker data (C3D samples a camera lost), with a per-marker report of what
// was filled and what could not be.
#pragma once

#include <string>
#include <vector>

#include "motion/motion.h"

namespace choreo {

enum class GapFill { Linear, Cubic };
GapFill parse_gap_fill(const std::string& text);  // "linear" | "cubic"

// One marker that had missing samples.
struct MarkerGaps {
  int point = 0;
  std::string name;
  int gaps = 0;    // runs of consecutive missing samples (leading/trailing runs included)
  int filled = 0;  // samples filled
  int left = 0;    // samples still missing (only a marker with no valid sample at all)
};

struct GapReport {
  std::vector<MarkerGaps> markers;  // in point order; markers without gaps are not listed
  int filled_samples() const;
  int left_samples() const;
  // One line per marker, e.g. "LTOE: 3 gaps, 17 samples filled"; "no gaps" when empty.
  std::string describe() const;
};

// Fills every missing sample in place and marks it valid. Interior gaps are interpolated between
// the valid samples around them: Linear joins the two straight; Cubic is a cubic Hermite curve
// whose end tangents are the one-frame differences just outside the gap (falling back to the
// chord where a neighbour is missing), so velocity is continuous. Leading and trailing gaps hold
// the nearest valid sample. A marker with no valid sample stays invalid and is reported. The
// mask is dropped when nothing is left missing.
GapReport fill_gaps(Motion& m, GapFill method = GapFill::Linear);

}  // namespace choreo

// Changing a take's frame rate by linear interpolation per point, keeping the validity mask
// honest: an interpolated sample is observed only if the samples it was made from were.
#pragma once

#include "motion/motion.h"

namespace choreo {

// Output frame k sits at time k / fps; it interpolates source frames i and i + 1 around
// u = k * m.fps / fps. The result has floor((m.frames - 1) * fps / m.fps) + 1 frames (so the
// last source frame is never extrapolated past). A sample is valid only when both source
// samples it blends are (only the one when it falls exactly on a source frame). Names, edges,
// skeleton, up axis and unit are kept. Throws choreo::Error (BadArgument) unless fps > 0.
Motion resample(const Motion& m, float fps);

}  // namespace choreo

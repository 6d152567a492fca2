// Coordinate conventions of a Motion: which axis is up and what unit positions are in. Both
// conversions touch the positions and the skeleton's rest offsets, so a converted BVH skeleton
// still matches its points.
#pragma once

#include "motion/motion.h"

namespace choreo {

// A proper rotation (determinant +1, handedness kept) by ±90° about x:
//   Y-up -> Z-up: (x, y, z) -> (x, -z, y)    (Blender's import convention)
//   Z-up -> Y-up: (x, y, z) -> (x, z, -y)    (its inverse)
// A body facing +z in Y-up faces -y in Z-up. No-op when `m.up == up`.
void convert_up_axis(Motion& m, UpAxis up);

// Scales positions and skeleton offsets by millimetres_per_unit(m.unit) / millimetres_per_unit(to)
// (cm -> mm multiplies by 10). Throws choreo::Error (BadArgument) when either unit is unknown.
void convert_unit(Motion& m, Unit to);

}  // namespace choreo

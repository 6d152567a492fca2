// C3D (the biomechanics marker format Vicon writes): header + parameter section, POINT labels,
// float and scaled-integer storage, Intel / DEC / SGI(MIPS) processor types, residual-based
// validity mask, analog samples interleaved with point frames. No Debian package reads C3D, so
// this is choreo's own compact reader and writer.
#pragma once

#include <string>
#include <string_view>

#include "motion/motion.h"
#include "motion/read_options.h"

namespace choreo {

enum class C3dProcessor { Intel = 84, Dec = 85, Mips = 86 };

struct C3dWriteOptions {
  C3dProcessor processor = C3dProcessor::Intel;
  bool integer_storage = false;  // true: 16-bit integers with a scale factor
  // Integer storage: units per integer step (the header's scale factor); 0 picks the largest
  // |coordinate| / 32000 so that the take fits. Float storage ignores it.
  float scale = 0.0f;
  bool descriptions = false;  // also write POINT:DESCRIPTIONS (a copy of each label)
};

// Gaps (a negative residual) become invalid samples in the mask, with zero positions. Where the
// header and the parameters disagree (DATA_START, frame count, scale, rate), the header wins and
// one warning per disagreement goes to stderr, as btk and ezc3d do. A file shorter than the
// header claims yields the complete frames present (with a warning). Also read, each with one
// warning, as other readers do:
//   * parameter records that run past the section's declared block count, up to the data start
//     (PhoeniX Technologies' files);
//   * repeated labels: every point is kept, the first with its label, the repeats as LABEL~2,
//     LABEL~3 ... (see unique_names in motion.h);
//   * model outputs stored as points (labels listed by POINT:ANGLES, FORCES, MOMENTS, POWERS,
//     SCALARS or REACTIONS, as Vicon's Plug-in Gait writes): skipped unless
//     ReadOptions::c3d_model_outputs, counted in Motion::skipped_model_outputs.
// A float32 rate within 1e-5 of an integer is that integer (25.0000019 Hz reads as 25).
// Parameter names in messages have their non-printable bytes escaped ("LA\x00ELS").
Motion read_c3d(const std::string& path, const ReadOptions& options = {});
// `name` is used in error and warning messages ("name: byte N: ...").
Motion parse_c3d(std::string_view bytes, const std::string& name, const ReadOptions& options = {});

// Throws (BadArgument) for takes C3D cannot hold: more than 65535 frames (the header's frame
// numbers are 16-bit), more than 32767 points, or coordinates that overflow integer storage.
std::string encode_c3d(const Motion& motion, const C3dWriteOptions& options = {});
void write_c3d(const std::string& path, const Motion& motion, const C3dWriteOptions& options = {});

}  // namespace choreo

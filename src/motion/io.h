// One entry point per direction, on files and on bytes: read any supported file (or bytes, such
// as a studio upload) into a Motion, write (or encode) a Motion in any supported format. The
// format is chosen by extension or by name from the table in motion/formats.h; each format's own
// parser/encoder lives in its own file pair (bvh.h, c3d.h, npy.h, json_io.h, csv.h). BVH and GLB
// output need joint rotations fitted to the positions: export/character_export.h owns it.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "motion/formats.h"
#include "motion/motion.h"
#include "motion/read_options.h"

namespace choreo {

// An NPY or CSV take listed in a takes.json beside it (what generate, vary and sample write into
// an --out directory) gets that index's point names (NPY), skeleton, edges, up, unit and frame
// rate (unless ReadOptions::fps is set); a takes.json that cannot be used is a warning.
Motion read_motion(const std::string& path, const ReadOptions& options = {});
// Writes atomically (temporary file + rename); never leaves a partial file.
void write_motion(const std::string& path, const Motion& motion);

// read_motion on bytes in memory: `name` picks the format by its extension and starts every
// error message ("bad.bvh:3: expected 'ROOT' ..."). No takes.json is consulted.
Motion parse_motion(std::string_view bytes, const std::string& name, const ReadOptions& options = {});
// The bytes write_motion writes; `name` starts error messages. BVH and GLB throw (BadArgument):
// they need fitted joint rotations, see encode_take in export/character_export.h.
std::string encode_motion(const Motion& motion, Format format, const std::string& name = "motion");

// Every readable file under the given files or directories (recursively), sorted; throws when a
// path does not exist or a directory holds no motion file. Inside directories, `takes.json` (the
// index that generation writes beside its takes) is not a take and is skipped.
std::vector<std::string> expand_motion_paths(const std::vector<std::string>& paths);

}  // namespace choreo

// One entry point per direction, on files and on bytes: read any supported file (or bytes, such
// as a studio upload) into a Motion, write (or encode) a Motion in any supported format. The
// format is chosen by extension (.bvh .c3d .npy .json .csv) or by name; each format's own
// parser/encoder lives in its own file pair (bvh.h, c3d.h, npy.h, json_io.h, csv.h). BVH output
// needs joint rotations fitted to the positions: export/bvh_export.h owns it.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "motion/motion.h"

namespace choreo {

enum class Format { Bvh, C3d, Npy, Json, Csv };

// Options that only some formats read; the others ignore them.
struct ReadOptions {
  // NPY: "auto" guesses from the shape and the other dims, "frames-points-xyz" (T, P, C) or
  // "points-frames-xyz" (P, T, C, the paper's layout).
  std::string npy_layout = "auto";
  // NPY/CSV: how many leading channels per point are xyz; extra channels are ignored.
  int channels = 3;
  float fps = 0.0f;          // NPY/CSV carry no frame rate: 0 means the format's default
  bool bvh_end_sites = false;  // BVH: also emit End Site positions as points
  // C3D: also read model outputs stored as points (the labels POINT:ANGLES, FORCES, MOMENTS,
  // POWERS, SCALARS and REACTIONS list); by default only markers are read.
  bool c3d_model_outputs = false;
  bool apply_presets = true;   // attach the built-in edges when names/count match a preset
};

Format format_from_path(const std::string& path);  // throws naming the unknown extension
const char* to_string(Format format);
// "bvh" | "c3d" | "npy" | "json" | "csv" (to_string's inverse); throws naming the expected ones.
Format parse_format(const std::string& name);

// An NPY or CSV take listed in a takes.json beside it (what generate, vary and sample write into
// an --out directory) gets that index's point names (NPY), skeleton, edges, up, unit and frame
// rate (unless ReadOptions::fps is set); a takes.json that cannot be used is a warning.
Motion read_motion(const std::string& path, const ReadOptions& options = {});
// Writes atomically (temporary file + rename); never leaves a partial file.
void write_motion(const std::string& path, const Motion& motion);

// read_motion on bytes in memory: `name` picks the format by its extension and starts every
// error message ("bad.bvh:3: expected 'ROOT' ..."). No takes.json is consulted.
Motion parse_motion(std::string_view bytes, const std::string& name, const ReadOptions& options = {});
// The bytes write_motion writes; `name` starts error messages. BVH throws (BadArgument): it
// needs fitted joint rotations, see export_bvh_text in export/bvh_export.h.
std::string encode_motion(const Motion& motion, Format format, const std::string& name = "motion");

// Every readable file under the given files or directories (recursively), sorted; throws when a
// path does not exist or a directory holds no motion file. Inside directories, `takes.json` (the
// index that generation writes beside its takes) is not a take and is skipped.
std::vector<std::string> expand_motion_paths(const std::vector<std::string>& paths);

}  // namespace choreo

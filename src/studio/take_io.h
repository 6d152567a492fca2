// What the browser sends and gets, over the format code of src/motion and src/export: uploads
// (parse_motion), the metadata the viewer needs, the binary frame layout, and downloads in
// every export format with their content types.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "motion/io.h"
#include "motion/motion.h"

namespace choreo::studio {

// parse_motion (motion/io.h): `name` (the upload's file name) picks the reader by its
// extension and starts every error message, e.g. "bad.bvh:3: expected 'ROOT' ...".
Motion decode_motion(const std::string& bytes, const std::string& name, const ReadOptions& options);

// names, edges ({"from":[..],"to":[..]}; from the skeleton when the take has no edge groups),
// parents, fps, up, unit, frames, points, has_mask, bounds {"min":[x,y,z],"max":[x,y,z]} and
// regions (the body-region groups the take has, motion/body_regions.h regions_of).
nlohmann::json take_metadata(const Motion& motion);

// frames × points × 3 float32, little endian, frame-major; masked samples are NaN.
std::string frames_little_endian(const Motion& motion);

struct ExportedFile {
  std::string bytes;
  std::string extension;     // "npy"
  std::string content_type;  // "application/octet-stream"
};
// format: a writable format's name (motion/formats.h); throws choreo::Error (BadArgument) for
// another one. BVH and GLB go through encode_take (export/character_export.h: the take's own
// skeleton, or one fitted to its markers, on `rig`: source, mixamo, vrm or ue5); `name` starts
// its error messages.
ExportedFile export_motion(const Motion& motion, const std::string& format, const std::string& name,
                           const std::string& rig = "source");

// GET /api/formats: the format table (motion/formats.h), {"formats": [{"name": "bvh",
// "extension": ".bvh", "label": "BVH", "content_type": .., "description": .., "read": true,
// "write": true, "fitted": true}, ...]} in the table's order, which the page's menus follow.
nlohmann::json formats_json();

}  // namespace choreo::studio

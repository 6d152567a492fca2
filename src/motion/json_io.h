// JSON motion: the paper's web layout `[point][frame][xyz]` (a bare nested array), and choreo's
// own self-describing object {"format":"choreo-motion","version":1,"fps":..,"names":[..],
// "edges":[..],"up":"y","unit":"cm","frames":[[x,y,z,...],...],"valid":[...],"skeleton":{..}}.
//
// Bare array (the paper's web page, e.g. shared/data/mariel): data[v][t] = [x, y, z], points =
// the outer dim; fps = ReadOptions::fps or 35 (the paper's capture rate); up = Z; unit unknown;
// a null sample is a gap. choreo object: "frames" holds points*3 numbers per frame; "valid" is
// null (all observed) or one row of 0/1 per frame; a null coordinate is a gap too; fps is the
// file's (ReadOptions::fps only fills in a missing one). Numbers are written as the shortest
// text that reads back to the identical float32. Errors name the JSON path, e.g.
// "take.json: frames[12] has 150 numbers, expected 159 (53 points × 3)".
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>

#include "motion/motion.h"
#include "motion/read_options.h"

namespace choreo {

Motion read_json(const std::string& path, const ReadOptions& options = {});
Motion parse_json_motion(std::string_view text, const std::string& name,
                         const ReadOptions& options = {});

void write_json(const std::string& path, const Motion& motion);
std::string encode_json(const Motion& motion);

// The choreo JSON object, also what the studio sends for metadata.
nlohmann::json motion_to_json(const Motion& motion);
Motion motion_from_json(const nlohmann::json& j, const std::string& name);

}  // namespace choreo

// JSON motion: the paper's web layout `[point][frame][xyz]` (a bare nested array), and choreo's
// own self-describing object {"format":"choreo-motion","version":1,"fps":..,"names":[..],
// "edges":[..],"up":"y","unit":"cm","frames":[[x,y,z,...],...],"valid":[...],"skeleton":{..}}.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>

#include "motion/io.h"
#include "motion/motion.h"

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

// Where generated takes go: `--out FILE.ext` writes that format (several takes become
// FILE_000.ext, FILE_001.ext, ...), `--out DIR` writes DIR/take_000.npy ... (or --format) plus a
// takes.json listing each take's settings (model, seed, σ, temperature, source, start frame),
// which `choreo eval-motion` reads back. Torch-free.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "motion/motion.h"

namespace choreo {

// Writes every take (each file atomically) and returns the paths written. `settings[k]` is
// take k's takes.json entry ("file", "frames" and "fps" are filled in); `format` is an extension
// without the dot ("npy", "bvh", "json", "csv") used for directories. Throws choreo::Error
// before writing anything when `format` is unknown or settings and takes differ in count.
std::vector<std::string> write_takes(const std::string& out, const std::string& format,
                                     const std::vector<Motion>& takes,
                                     const std::vector<nlohmann::json>& settings);

// True when `out` names a file of a known motion format (by extension).
bool is_motion_file_path(const std::string& out);

}  // namespace choreo

// CSV: one row per frame, a header of `name_x,name_y,name_z` columns (what mocap software
// exports); an optional leading `frame` or `time` column is recognised. Empty cells are gaps.
#pragma once

#include <string>
#include <string_view>

#include "motion/io.h"
#include "motion/motion.h"

namespace choreo {

Motion read_csv(const std::string& path, const ReadOptions& options = {});
Motion parse_csv(std::string_view text, const std::string& name, const ReadOptions& options = {});

void write_csv(const std::string& path, const Motion& motion);
std::string encode_csv(const Motion& motion);

}  // namespace choreo

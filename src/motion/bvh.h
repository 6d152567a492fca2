// BVH (Biovision hierarchy) reader: full hierarchy, End Sites, any channel order, translation
// channels on any joint, per-joint rotation orders, forward kinematics to world positions.
// Points are the joints in file order (End Sites only with ReadOptions::bvh_end_sites).
#pragma once

#include <string>
#include <string_view>

#include "motion/io.h"
#include "motion/motion.h"

namespace choreo {

Motion read_bvh(const std::string& path, const ReadOptions& options = {});
// `name` is used in error messages ("name:line: ...").
Motion parse_bvh(std::string_view text, const std::string& name, const ReadOptions& options = {});

}  // namespace choreo

// Built-in layouts: the paper's 53 Vicon markers with the marker groups its figures draw, and the
// 15-point layout of the paper's web page. A Motion whose names (or, for unnamed data, point
// count) match a preset gets that preset's edges.
#pragma once

#include <string>
#include <vector>

#include "motion/motion.h"

namespace choreo {

struct PointPreset {
  std::string name;                  // "vicon-53", "web-15"
  std::vector<std::string> names;    // point names in array order
  std::vector<Edge> edges;           // stick-figure lines between groups
};

const PointPreset& vicon53_preset();
const PointPreset& web15_preset();

// Attaches edges (and names for anonymous data) when `m` matches a preset; returns the preset's
// name or "" when none matched. Leaves existing edges alone.
std::string apply_matching_preset(Motion& m);

// Edges from a skeleton: one line from each joint to its parent.
std::vector<Edge> edges_from_skeleton(const Skeleton& skeleton);

// Edge groups by marker name, e.g. {{"LHEL"}, {"LTOE"}}; names absent from `m` are dropped and
// an edge whose group ends up empty is skipped.
std::vector<Edge> edges_from_groups(
    const Motion& m, const std::vector<std::pair<std::vector<std::string>, std::vector<std::string>>>& groups);

}  // namespace choreo

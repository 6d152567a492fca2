// CSV: one row per frame, a header of `name_x,name_y,name_z` columns (what mocap software
// exports); an optional leading `frame` or `time` column is recognised. Empty cells are gaps.
//
// Column names: NAME_x / NAME_X, also NAME:x, NAME.x and "NAME x" (split at the last separator;
// the axis letter is case-insensitive); a point's x, y, z columns come in that order, and any
// further columns of the same point ("LKNE_residual") are ignored. A sample whose x, y or z cell
// is empty or "NaN" is a gap (position 0, mask 0). The frame column's values are not read. A
// `time` column (seconds, strictly increasing) gives fps = (rows-1) / (last-first) when
// ReadOptions::fps is 0; otherwise fps = ReadOptions::fps or 30. Up axis Y, unit unknown.
// The writer emits `frame,NAME_x,NAME_y,NAME_z,...`, gaps as empty cells, and each float as the
// shortest text that reads back to the same float (the frame rate is not stored).
#pragma once

#include <string>
#include <string_view>

#include "motion/motion.h"
#include "motion/read_options.h"

namespace choreo {

Motion read_csv(const std::string& path, const ReadOptions& options = {});
Motion parse_csv(std::string_view text, const std::string& name, const ReadOptions& options = {});

void write_csv(const std::string& path, const Motion& motion);
std::string encode_csv(const Motion& motion);

}  // namespace choreo

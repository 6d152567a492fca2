// What a choreographer asks of a directed generation (generate/fill.h): which frames to make anew
// (gaps), which joints (a body region), where the body must be at given moments (keys) and
// where it travels (a floor path). Parsing and checking of the CLI's and the studio's spellings
// live here, torch-free; every error names the flag or file, the place and what was expected.
//
//   FillRequest r;
//   r.gaps = {parse_gap("120:180", take.fps)};               // frames [120, 180)
//   r.joints = resolve_region(take, "arms");                  // motion/body_regions.h
//   r.keys = read_keys("keys.csv", take);                     // "2.0s, RightHand, 0.4, 1.5, 0.1"
//   r.path = read_path("path.csv");                           // "time,x,z" rows
//   validate_fill_request(r, take);
//
// The keys file: one key per line, '#' starts a comment, blank lines are skipped:
//   FRAME_OR_TIME, JOINT [, X, Y, Z]
// FRAME_OR_TIME is a frame number (60) or seconds with an 's' (2.0s, rounded to the nearest
// frame). JOINT is a point name, or '*' for the whole body. Without coordinates the key holds the
// input's own pose at that frame (a pinned keyframe inside a gap); with them the joint must be at
// (X, Y, Z), in the input's room and unit. A whole-body key takes no coordinates.
//
// The path file: rows "TIME, X, Z" (seconds; the two horizontal coordinates in the input's room
// and unit: x and z for a Y-up take, x and y for a Z-up one); an optional header row; times
// ascending. Within each gap the body's centre follows the path, joined to where the input
// stands just before and just after the gap.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "motion/motion.h"

namespace choreo {

struct Gap {
  int start = 0;  // first frame made anew
  int end = 0;    // one past the last
};

struct FillKey {
  int frame = 0;
  int point = -1;             // -1: the whole body (the input's pose at `frame`)
  std::optional<Vec3> at;     // where `point` must be, in the room; unset: the input's own
  int line = 0;               // the keys file's line, for messages (0: not from a file)
};

struct PathPoint {
  double seconds = 0;
  float h0 = 0, h1 = 0;  // the horizontal coordinates (x, z for Y up; x, y for Z up)
};

struct FillRequest {
  std::vector<Gap> gaps;        // sorted, disjoint
  std::vector<int> joints;      // the points made anew inside the gaps; empty = every point
  std::vector<FillKey> keys;    // each inside a gap
  std::vector<PathPoint> path;  // the centre's floor path; empty = the model's own travel
  std::string keys_file, path_file;  // for messages
};

// "S:E" (frames) or "1.5s:3.5s" (seconds at `fps`, rounded to frames). Throws choreo::Error
// (BadArgument) naming the text: "--gap '80': expected S:E (frames, e.g. 120:180, or seconds,
// e.g. 4s:6s)".
Gap parse_gap(const std::string& text, float fps);

// Reads a keys file (format above) against the take it constrains. Throws choreo::Error naming
// the file and line: an unknown joint (listing a few of the take's names), a bad number, a frame
// or time outside the take, coordinates on a whole-body key.
std::vector<FillKey> read_keys(const std::string& path, const Motion& take);
std::vector<FillKey> parse_keys(const std::string& text, const std::string& name, const Motion& take);

// Reads a path file (format above). Throws choreo::Error naming the file and line: a row that
// is not three numbers, times that do not ascend, fewer than one row.
std::vector<PathPoint> read_path(const std::string& path);
std::vector<PathPoint> parse_path(const std::string& text, const std::string& name);

// Checks a request against its take and sorts its gaps; throws choreo::Error (BadArgument):
// no gap; a gap empty or outside the take; two gaps that overlap or touch ("gaps 100:150 and
// 140:200 overlap or touch: ask for one gap 100:200"); a key outside every gap; a whole-body key
// together with a body region; a key on a joint outside the region; a path with no row inside
// a gap, or a path together with a body region.
void validate_fill_request(FillRequest& request, const Motion& take);

}  // namespace choreo

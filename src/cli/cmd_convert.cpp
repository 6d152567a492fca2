// `choreo convert IN OUT`: between every format choreo reads and writes, optionally through the
// paper's preprocessing steps (applied in a fixed order, listed in --help).
#include <fmt/format.h>

#include <sstream>

#include "cli/commands.h"
#include "cli/read_flags.h"
#include "motion/error.h"
#include "motion/io.h"
#include "preprocess/canonical.h"
#include "preprocess/coordinates.h"
#include "preprocess/gaps.h"
#include "preprocess/resample.h"

namespace choreo::cli {

namespace {

struct ConvertArgs {
  std::string input;
  std::string output;
  ReadOptions read;
  std::string points;
  std::string fill = "none";
  std::string unit;
  std::string up;
  float fps = 0.0f;
  bool center = false;
  bool remove_orientation = false;
  bool normalize = false;
  bool quiet = false;
};

std::vector<int> parse_point_list(const Motion& m, const std::string& list) {
  std::vector<int> out;
  std::stringstream in(list);
  std::vector<std::string> unknown;
  for (std::string name; std::getline(in, name, ',');) {
    if (name.empty()) continue;
    int i = m.point_index(name);
    if (i < 0)
      unknown.push_back(name);
    else
      out.push_back(i);
  }
  if (!unknown.empty()) {
    std::string names;
    for (auto& n : unknown) names += (names.empty() ? "" : ", ") + n;
    throw_bad_argument("--points: no point named " + names + " in the input");
  }
  if (out.empty()) throw_bad_argument("--points: the list is empty");
  return out;
}

void run_convert(const ConvertArgs& a) {
  Motion m = read_motion(a.input, a.read);
  if (!a.points.empty()) m = m.select_points(parse_point_list(m, a.points));
  if (a.fill != "none") {
    GapReport report = fill_gaps(m, parse_gap_fill(a.fill));
    if (!a.quiet && !report.markers.empty()) fmt::print(stderr, "{}\n", report.describe());
  }
  if (!a.unit.empty()) convert_unit(m, parse_unit(a.unit));
  if (!a.up.empty()) convert_up_axis(m, parse_up_axis(a.up));
  if (a.fps > 0) m = resample(m, a.fps);
  if (a.remove_orientation)
    remove_orientation(m);  // centres too
  else if (a.center)
    center_frames(m);
  if (a.normalize) normalize_to_unit_cube(m);
  write_motion(a.output, m);
  if (!a.quiet)
    fmt::print("{} -> {}: {} frames, {} points, {:g} fps\n", a.input, a.output, m.frames,
               m.points, m.fps);
}

}  // namespace

void register_convert(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "convert",
      "Convert between " + format_extensions(FormatUse::WritePositions, " ", " ") +
          " (reading .bvh too), optionally preprocessing.\n"
          "Steps run in this order: --points, --fill-gaps, --unit, --up, --fps, --center / "
          "--remove-orientation, --normalize. For BVH and GLB output use `choreo export`.");
  auto a = std::make_shared<ConvertArgs>();
  cmd->add_option("input", a->input, "Input motion file")->required();
  cmd->add_option("output", a->output, "Output file; its extension picks the format")->required();
  add_read_flags(cmd, a->read);
  cmd->add_option("--points", a->points, "Keep only these points, comma-separated names");
  cmd->add_option("--fill-gaps", a->fill, "Fill missing marker samples: none, linear or cubic")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "linear", "cubic"}));
  cmd->add_option("--unit", a->unit, "Convert positions to mm, cm or m (needs a known unit)")
      ->check(CLI::IsMember({"mm", "cm", "m"}));
  cmd->add_option("--up", a->up, "Make y or z the up axis (a rotation, handedness kept)")
      ->check(CLI::IsMember({"y", "z"}));
  cmd->add_option("--fps", a->fps, "Resample to this frame rate (linear interpolation)")
      ->check(CLI::Range(0.1f, 10000.0f));
  cmd->add_flag("--center", a->center, "Subtract each frame's mean horizontal position");
  cmd->add_flag("--remove-orientation", a->remove_orientation,
                "Centre each frame and turn it to face a fixed direction (from hips/shoulders)");
  cmd->add_flag("--normalize", a->normalize, "Scale into the unit cube (unit becomes unknown)");
  cmd->add_flag("-q,--quiet", a->quiet, "Print nothing on success");
  cmd->callback([a] { run_convert(*a); });
}

}  // namespace choreo::cli

// `choreo export IN OUT`: a take to a file other tools open. OUT.bvh fits joint rotations to the
// positions (export/bvh_export.h); OUT.c3d .npy .json .csv are plain writes (motion/io.h).
#include <fmt/format.h>

#include <filesystem>

#include "cli/commands.h"
#include "cli/read_flags.h"
#include "export/bvh_export.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo::cli {

void register_export(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export", "Write a take for Blender, Unity, Vicon: OUT.bvh fits a skeleton's joint "
                "rotations to the positions; .c3d .npy .json .csv are written as they are");
  struct Args {
    std::string input, output, skeleton, order, unit;
    ReadOptions read;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("input", args->input, "Motion file (.bvh .c3d .npy .json .csv)")->required();
  cmd->add_option("output", args->output, "Output file (.bvh .c3d .npy .json .csv)")->required();
  cmd->add_option("--skeleton", args->skeleton,
                  "BVH: hierarchy and rest offsets from this BVH (default: the take's own, or one "
                  "built from Plug-in-Gait markers)");
  cmd->add_option("--order", args->order,
                  "BVH: rotation channel order of every joint (default: the skeleton's, ZXY where "
                  "it has none)")
      ->check(CLI::IsMember({"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}));
  cmd->add_option("--unit", args->unit, "BVH: unit of the written file, mm, cm or m (default: the take's)")
      ->check(CLI::IsMember({"mm", "cm", "m"}));
  add_read_flags(cmd, args->read);
  cmd->callback([args] {
    const Format out_format = format_from_path(args->output);
    // A BVH input brings its End Sites along: they give the leaf joints (head, hands, feet)
    // their rotation and their End Site offsets.
    ReadOptions read = args->read;
    if (out_format == Format::Bvh && format_from_path(args->input) == Format::Bvh)
      read.bvh_end_sites = true;
    const Motion take = read_motion(args->input, read);
    if (out_format != Format::Bvh) {
      if (!args->order.empty() || !args->unit.empty())
        throw_bad_argument("--order and --unit apply to BVH output only");
      write_motion(args->output, take);
      fmt::print("{}: {} frames, {} points\n", args->output, take.frames, take.points);
      return;
    }
    BvhExportOptions options;
    options.rotation_order = args->order;
    if (!args->unit.empty()) options.unit = parse_unit(args->unit);
    const BvhExportStats s = export_bvh(args->output, take, args->input, args->skeleton, options);
    if (s.degenerate_frames > 0)
      fmt::print(stderr, "{} frames had degenerate joints; last good rotation held\n",
                 s.degenerate_frames);
    std::string free;
    for (const auto& j : s.free_joints) free += (free.empty() ? "" : ", ") + j;
    fmt::print("{}: {} frames, {} joints{}\n", args->output, s.frames, s.joints,
               free.empty() ? "" : "; translation channels kept on " + free);
    if (s.mm_per_unit > 0)
      fmt::print("joint position error: mean {:.4f} mm, max {:.4f} mm ({} at frame {})\n",
                 s.mean_error * s.mm_per_unit, s.max_error * s.mm_per_unit, s.max_error_joint,
                 s.max_error_frame);
    else
      fmt::print("joint position error: mean {:.6g}, max {:.6g} (take units) ({} at frame {})\n",
                 s.mean_error, s.max_error, s.max_error_joint, s.max_error_frame);
  });
}

}  // namespace choreo::cli

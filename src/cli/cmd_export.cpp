// `choreo export IN OUT`: a take to a file other tools open. OUT.bvh and OUT.glb fit joint
// rotations to the positions, on the capture's skeleton or a rig's (export/character_export.h);
// OUT.c3d .npy .json .csv are plain writes (motion/io.h).
#include <fmt/format.h>

#include <filesystem>

#include "cli/commands.h"
#include "cli/character_flags.h"
#include "cli/output_flags.h"
#include "cli/read_flags.h"
#include "duet/duet_take.h"
#include "export/character_export.h"
#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo::cli {

void register_export(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export",
      "Write a take for Blender, Unity, three.js, Vicon: OUT.bvh and OUT.glb (glTF) fit "
      "a skeleton's joint rotations to the positions, on the capture's names or a rig's "
      "(--rig); " +
          format_extensions(FormatUse::WritePositions, " ", " ") + " are written as they are");
  struct Args {
    std::string input, output, skeleton, order, unit, rig = "source", rig_map;
    bool no_mesh = false, clean_feet = false;
    ReadOptions read;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("input", args->input,
                  "Motion file (" + format_extensions(FormatUse::Read, " ", " ") + ")")
      ->required();
  cmd->add_option("output", args->output,
                  "Output file (" + format_extensions(FormatUse::Write, " ", " ") + ")")
      ->required();
  cmd->add_option("--skeleton", args->skeleton,
                  "BVH/GLB: hierarchy and rest offsets from this BVH (default: the take's own, or "
                  "one built from Plug-in-Gait markers)");
  add_rig_flags(cmd, args->rig, args->rig_map, args->no_mesh);
  cmd->add_option("--order", args->order,
                  "BVH: rotation channel order of every joint (default: the skeleton's, ZXY where "
                  "it has none)")
      ->check(CLI::IsMember({"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}));
  cmd->add_option("--unit", args->unit, "BVH: unit of the written file, mm, cm or m (default: the take's)")
      ->check(CLI::IsMember({"mm", "cm", "m"}));
  add_clean_feet_flag(cmd, args->clean_feet);
  add_read_flags(cmd, args->read);
  cmd->callback([args] {
    // An unknown extension throws before anything is read.
    const FormatInfo& out_format = format_info(format_from_path(args->output, FormatUse::Write));
    const bool character = out_format.fitted;
    const bool glb = out_format.format == Format::Glb;
    CharacterOptions options = character_options(args->rig, args->rig_map, args->no_mesh);
    // A BVH input brings its End Sites along: they give the leaf joints (head, hands, feet)
    // their rotation and their End Site offsets.
    ReadOptions read = args->read;
    if ((character || options.rig != Rig::Source) && format_from_path(args->input) == Format::Bvh)
      read.bvh_end_sites = true;
    options.skeleton_path = args->skeleton;
    Motion take = read_motion(args->input, read);
    if (args->clean_feet) {
      require_feet(take, args->input);
      std::vector<Motion> one{std::move(take)};
      std::vector<GeneratedTakeRecord> no_records;
      clean_takes_feet(one, no_records, args->input);
      take = std::move(one.front());
    }
    if (!character) {
      if (!args->order.empty() || !args->unit.empty())
        throw_bad_argument("--order and --unit apply to BVH output only");
      if (args->no_mesh) throw_bad_argument("--no-mesh applies to GLB output only");
      // With a rig, the positions the rig's file would reproduce, under the rig's names.
      RigMap map;
      const Motion out = retarget_take(take, args->input, options, &map);
      print_rig_report(map);
      write_motion(args->output, out);
      fmt::print("{}: {} frames, {} points\n", args->output, out.frames, out.points);
      return;
    }
    if (is_duet(take)) {
      // One figure per BVH or GLB file: a couple becomes OUT_lead.EXT and OUT_follow.EXT, both
      // encoded before either is written.
      const DuetPair pair = split_duet(take, args->input);
      std::vector<std::pair<std::string, std::string>> files;
      for (DuetRole role : {DuetRole::Lead, DuetRole::Follow}) {
        CharacterExport report;
        const std::string path = duet_dancer_path(args->output, role);
        files.emplace_back(path, encode_character(pair.dancer(role), path, options, &report,
                                                  fmt::format("{} ({})", args->input, to_string(role))));
        print_rig_report(report.map);
      }
      for (const auto& [path, bytes] : files) write_file_atomically(path, bytes);
      fmt::print("{} and {}: the lead and the follower, {} frames each\n", files[0].first, files[1].first,
                 take.frames);
      return;
    }
    if (glb && (!args->order.empty() || !args->unit.empty()))
      throw_bad_argument("--order and --unit apply to BVH output only (glTF is metres, quaternions)");
    if (!glb && args->no_mesh) throw_bad_argument("--no-mesh applies to GLB output only");
    options.bvh.rotation_order = args->order;
    if (!args->unit.empty()) options.bvh.unit = parse_unit(args->unit);
    CharacterExport report;
    const std::string bytes = encode_character(take, args->output, options, &report, args->input);
    write_file_atomically(args->output, bytes);
    print_rig_report(report.map);
    if (!report.unit_note.empty()) fmt::print(stderr, "{}\n", report.unit_note);
    const BvhExportStats& s = report.fitted.stats;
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

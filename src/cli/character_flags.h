// Flags of every subcommand that writes a character (BVH or GLB): the rig its joints are named
// and posed for, a mapping file, and the figure's mesh.
#pragma once

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <string>

#include "export/character_export.h"
#include "export/rig_map.h"

namespace choreo::cli {

inline void add_rig_flags(CLI::App* cmd, std::string& rig, std::string& rig_map, bool& no_mesh) {
  cmd->add_option("--rig", rig,
                  "BVH/GLB: joint names, hierarchy and T-pose rest of this rig: source (the "
                  "capture's), mixamo, vrm or ue5 (docs/export.md)")
      ->capture_default_str()
      ->check(CLI::IsMember({"source", "mixamo", "vrm", "ue5"}));
  cmd->add_option("--rig-map", rig_map,
                  "With --rig: a JSON file mapping source joints to rig bones "
                  "({\"lShldr\": \"mixamorig:LeftArm\", ...}); the rest is found by name and shape")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--no-mesh", no_mesh, "GLB: the bare skeleton, without the figure's mesh");
}

// The same flags for the commands that write generated takes (--out FILE.glb, --format glb).
struct CharacterFlags {
  std::string rig = "source", rig_map;
  bool no_mesh = false;
};
inline void add_rig_flags(CLI::App* cmd, CharacterFlags& flags) {
  add_rig_flags(cmd, flags.rig, flags.rig_map, flags.no_mesh);
}

inline CharacterOptions character_options(const std::string& rig, const std::string& rig_map,
                                          bool no_mesh) {
  CharacterOptions o;
  o.rig = parse_rig(rig);
  o.rig_map_path = rig_map;
  o.mesh = !no_mesh;
  return o;
}

inline CharacterOptions character_options(const CharacterFlags& flags) {
  return character_options(flags.rig, flags.rig_map, flags.no_mesh);
}

// What the map left out: never silently.
inline void print_rig_report(const RigMap& map) {
  if (map.rig == Rig::Source) return;
  auto list = [](const std::vector<std::string>& names) {
    std::string out;
    for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
    return out;
  };
  if (!map.unmapped.empty())
    fmt::print(stderr, "{} rig: {} source joint{} not mapped (not written): {}\n",
               to_string(map.rig), map.unmapped.size(), map.unmapped.size() == 1 ? "" : "s",
               list(map.unmapped));
  if (!map.missing.empty())
    fmt::print(stderr, "{} rig: {} bone{} without a source joint (not written): {}\n",
               to_string(map.rig), map.missing.size(), map.missing.size() == 1 ? "" : "s",
               list(map.missing));
}

}  // namespace choreo::cli

// Rig bone maps: a take's motion expressed on another character's skeleton — Mixamo's, VRM's
// humanoid or Unreal Engine 5's Manny — so that a character rigged for that tool takes the dance
// without hand mapping. The map from the capture's joints to the rig's bones is found from the
// names (left/right) and the skeleton's shape (which branch of the hips rises, which bone of an
// arm is long), and can be given, in part or whole, as a JSON file. The retargeted take's
// skeleton is the rig's hierarchy (limited to the bones the capture supplies) in the rig's T-pose
// — Y up, facing +Z, arms out along ±X, legs straight down — with the capture's bone lengths, so
// the rotations fitted to it (bvh_export.h) are relative to that T-pose, as the rig's tools expect.
//
//   const RigMap map = find_rig_map(take, Rig::Mixamo, "");           // or a mapping file's text
//   for (const auto& j : map.unmapped) fmt::print("not mapped: {}\n", j);
//   const Motion on_rig = retarget_to_rig(take, map, "take.bvh");     // names mixamorig:Hips ...
//   BvhExport out = fit_bvh(on_rig, on_rig, {});
//
// docs/export.md has the table of each rig's bones and the source joints they take.
#pragma once

#include <string>
#include <vector>

#include "motion/motion.h"

namespace choreo {

enum class Rig { Source, Mixamo, Vrm, Ue5 };

// "source" | "mixamo" | "vrm" | "ue5"; throws (BadArgument) naming the choices.
Rig parse_rig(const std::string& text);
const char* to_string(Rig rig);

// One bone of a rig, in the rig's hierarchy order (parents first).
struct RigBone {
  std::string name;     // e.g. "mixamorig:LeftArm"
  int parent = -1;      // index into the rig's bones
};
// The rig's full hierarchy. Empty for Rig::Source.
const std::vector<RigBone>& rig_bones(Rig rig);

struct RigMap {
  Rig rig = Rig::Source;
  // For each bone of rig_bones(rig): the source point (an index into the take) it takes, -1
  // when the capture has no such joint (listed in `missing`).
  std::vector<int> source;
  std::vector<std::string> unmapped;  // source joints no rig bone takes (fingers, eyes, extra spine)
  std::vector<std::string> missing;   // rig bones the capture has no joint for
};

// The map for a take with a skeleton (its points, end sites included when read with
// bvh_end_sites). `mapping_json` (may be empty) is the text of a mapping file, an object from
// source joint names to rig bone names ({"lShldr": "mixamorig:LeftArm", ...}); its entries
// replace what was found. `name` and `mapping_name` prefix error messages. Throws (BadInput)
// for a take without a skeleton (choreo export fits one from markers), a mapping file naming a
// joint the take lacks or a bone the rig lacks, or a skeleton whose hips, legs or arms cannot
// be told apart (give a mapping file).
RigMap find_rig_map(const Motion& take, Rig rig, const std::string& mapping_json,
                    const std::string& name = "motion",
                    const std::string& mapping_name = "mapping file");

// The take on the rig: one point per mapped rig bone (named as the rig names it) plus an End
// Site below each leaf that the capture has a further joint for, positions copied from `take`,
// and a Skeleton in the rig's T-pose (offsets with the capture's rest bone lengths; the hips
// keep their rest height). `positions` supplies the frames: `take` itself, or a take of the
// same points (a generated take of a model trained on it; matched by name, or by index where
// its names are p0, p1 ...). The T-pose is read from the pose in which the body stands tallest
// among the frames of `reference` (default: `skeleton_take`'s, or `positions`' when it has
// none); a stream that retargets frame by frame passes the same reference every time, so that
// its rig keeps one rest.
Motion retarget_to_rig(const Motion& take, const RigMap& map, const std::string& name = "motion");
Motion retarget_to_rig(const Motion& skeleton_take, const Motion& positions, const RigMap& map,
                       const std::string& name = "motion", const Motion* reference = nullptr);

}  // namespace choreo

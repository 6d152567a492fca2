// A take as a character other tools animate: BVH (Blender, MotionBuilder) or glTF binary (GLB:
// three.js, Blender, Godot, Unity's glTFast, Unreal), on the capture's own skeleton or on a rig's
// (rig_map.h). One place decides which skeleton a take is fitted to — the one in
// `skeleton_path`, the take's own (a BVH, or a model trained on one), or one built from
// Plug-in-Gait markers — so `choreo export`, the generating commands' --out and the studio's
// downloads write the same file for the same take.
//
//   CharacterOptions o;  o.rig = Rig::Mixamo;
//   write_file_atomically("dance.glb", encode_character(take, "dance.glb", o));
#pragma once

#include <string>

#include "export/bvh_export.h"
#include "export/rig_map.h"
#include "motion/formats.h"
#include "motion/motion.h"

namespace choreo {

struct CharacterOptions {
  std::string skeleton_path;  // a BVH whose hierarchy and rest offsets to use ("": see above)
  Rig rig = Rig::Source;
  std::string rig_map_path;   // a JSON map from source joints to rig bones ("": found)
  BvhExportOptions bvh;       // BVH: rotation order and unit (GLB is always metres)
  bool mesh = true;           // GLB: a skinned figure; false writes the bare skeleton
};

struct CharacterExport {
  BvhExport fitted;
  RigMap map;                 // rig == Source: nothing mapped
  std::string unit_note;      // why a unit was assumed, when the take did not say
};

// True for the extensions encode_character writes: the table's fitted formats, .bvh and .glb.
bool is_character_path(const std::string& path);
bool is_glb_path(const std::string& path);

// Fits the take's joint rotations as the file at `path` (.bvh or .glb, which decides the unit
// and axes: GLB is metres, Y up) will hold them. `name` prefixes error messages: a take without
// a skeleton that is not Plug-in-Gait markers, a rig that cannot be mapped, a missing joint.
CharacterExport fit_character(const Motion& motion, const std::string& name, const std::string& path,
                              const CharacterOptions& options);

// The take's positions on the rig's points (named as the rig names them), with the rig's
// T-pose skeleton: what the fitted file reproduces, for position formats (JSON, NPY) and tests.
// Rig::Source returns the take. `map` (may be null) receives what was mapped.
Motion retarget_take(const Motion& motion, const std::string& name, const CharacterOptions& options,
                     RigMap* map = nullptr);

// The file's bytes (BVH text or GLB); `report` (may be null) receives the fit's figures.
std::string encode_character(const Motion& motion, const std::string& path,
                             const CharacterOptions& options, CharacterExport* report = nullptr,
                             const std::string& name = "");

// The one encoder of every writable format (motion/formats.h): BVH and GLB through
// encode_character with `options`, the others as they are (encode_motion, which ignores
// `options` and `report`). `name` starts error messages.
std::string encode_take(const Motion& motion, Format format, const std::string& name,
                        const CharacterOptions& options = {}, CharacterExport* report = nullptr);

// BVH on the capture's skeleton, as bytes (the studio's downloads) and as a file written
// atomically; `stats` may be null.
std::string export_bvh_text(const Motion& motion, const std::string& motion_name,
                            const std::string& skeleton_path = "",
                            const BvhExportOptions& options = {}, BvhExportStats* stats = nullptr);
BvhExportStats export_bvh(const std::string& path, const Motion& motion,
                          const std::string& motion_name, const std::string& skeleton_path,
                          const BvhExportOptions& options);

}  // namespace choreo

#include "export/character_export.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "export/gltf_writer.h"
#include "export/marker_skeleton.h"
#include "motion/atomic_file.h"
#include "motion/bvh.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo {

namespace {

// A unit for a take that does not say (NPY, CSV): a person stands 1–2.5 m tall, so the spread of
// the first frame along the up axis tells metres, centimetres and millimetres apart.
Unit guess_unit(const Motion& m, std::string& note, const std::string& name) {
  double lo = INFINITY, hi = -INFINITY;
  const int axis = m.up == UpAxis::Z ? 2 : 1;
  for (int f = 0; f < std::min(m.frames, 30); ++f)
    for (int p = 0; p < m.points; ++p)
      if (m.is_valid(f, p) && std::isfinite(m.at(f, p)[axis]))
        lo = std::min(lo, double(m.at(f, p)[axis])), hi = std::max(hi, double(m.at(f, p)[axis]));
  const double height = hi > lo ? hi - lo : 0.0;
  const Unit unit = height < 10 ? Unit::Metre : height < 1000 ? Unit::Centimetre : Unit::Millimetre;
  note = fmt::format("{}: the take does not say its unit; taken as {} (the body spans {:.4g} along "
                     "its up axis)",
                     name, to_string(unit), height);
  return unit;
}

}  // namespace

bool is_glb_path(const std::string& path) {
  const FormatInfo* f = find_format_for_path(path);
  return f && f->format == Format::Glb;
}

bool is_character_path(const std::string& path) {
  const FormatInfo* f = find_format_for_path(path);
  return f && f->fitted;
}

namespace {

// The positions and the skeleton they are fitted to (see the header).
void choose_skeleton(Motion& motion, Motion& skeleton, const std::string& name,
                     const std::string& path, const CharacterOptions& options) {
  if (!options.skeleton_path.empty()) {
    ReadOptions read;
    read.bvh_end_sites = true;
    skeleton = read_bvh(options.skeleton_path, read);
  } else if (motion.skeleton) {
    skeleton = motion;
  } else {
    try {
      motion = joints_from_markers(motion, name);
    } catch (const Error& e) {
      throw_bad_input(name, fmt::format(
          "{} needs a skeleton, and this take has none: its {} points have no hierarchy, and "
          "they are not Plug-in-Gait markers ({}); fit one with `choreo export TAKE OUT --skeleton "
          "SKELETON.bvh`",
          is_glb_path(path) ? "glTF" : "BVH", motion.points, e.what()));
    }
    skeleton = motion;
  }
}

Motion on_rig(const Motion& motion, const Motion& skeleton, const std::string& name,
              const CharacterOptions& options, RigMap& map) {
  const std::string mapping =
      options.rig_map_path.empty() ? std::string() : read_file(options.rig_map_path);
  map = find_rig_map(skeleton, options.rig, mapping, name,
                     options.rig_map_path.empty() ? "mapping file" : options.rig_map_path);
  return retarget_to_rig(skeleton, motion, map, name);
}

}  // namespace

Motion retarget_take(const Motion& motion_in, const std::string& name,
                     const CharacterOptions& options, RigMap* map) {
  if (options.rig == Rig::Source) return motion_in;
  Motion motion = motion_in, skeleton;
  choose_skeleton(motion, skeleton, name, "", options);
  RigMap found;
  Motion out = on_rig(motion, skeleton, name, options, found);
  if (map) *map = std::move(found);
  return out;
}

CharacterExport fit_character(const Motion& motion_in, const std::string& name,
                              const std::string& path, const CharacterOptions& options) {
  if (options.rig == Rig::Source && !options.rig_map_path.empty())
    throw_bad_argument("--rig-map needs --rig mixamo, vrm or ue5 (the rig the map names bones of)");
  CharacterExport out;
  Motion motion = motion_in, skeleton;
  choose_skeleton(motion, skeleton, name, path, options);

  BvhExportOptions bvh = options.bvh;
  if (is_glb_path(path)) {
    // glTF is metres and Y up; the fit already turns Z-up takes.
    bvh.unit = Unit::Metre;
    if (motion.unit == Unit::Unknown && skeleton.unit == Unit::Unknown) {
      motion.unit = guess_unit(motion, out.unit_note, name);
      skeleton.unit = motion.unit;
    }
  }
  if (options.rig == Rig::Source) {
    out.fitted = fit_bvh(motion, skeleton, bvh, name);
  } else {
    const Motion rigged = on_rig(motion, skeleton, name, options, out.map);
    out.fitted = fit_bvh(rigged, rigged, bvh, name);
  }
  return out;
}

std::string encode_character(const Motion& motion, const std::string& path,
                             const CharacterOptions& options, CharacterExport* report,
                             const std::string& name) {
  if (!is_character_path(path))
    throw_bad_argument(path + ": a character is written as " +
                       format_extensions(FormatUse::WriteFitted));
  CharacterExport fitted = fit_character(motion, name.empty() ? path : name, path, options);
  std::string bytes;
  if (is_glb_path(path)) {
    GlbOptions glb;
    glb.mesh = options.mesh;
    bytes = format_glb(fitted.fitted.take, glb);
  } else {
    bytes = format_bvh(fitted.fitted.take);
  }
  if (report) *report = std::move(fitted);
  return bytes;
}

std::string encode_take(const Motion& motion, Format format, const std::string& name,
                        const CharacterOptions& options, CharacterExport* report) {
  const FormatInfo& info = format_info(format);
  if (!info.fitted) return encode_motion(motion, format, name);
  // The fit reads the format from a path's extension.
  return encode_character(motion, std::string("take") + info.extension, options, report, name);
}

std::string export_bvh_text(const Motion& motion, const std::string& motion_name,
                            const std::string& skeleton_path, const BvhExportOptions& options,
                            BvhExportStats* stats) {
  CharacterOptions o;
  o.skeleton_path = skeleton_path;
  o.bvh = options;
  CharacterExport report;
  std::string text = encode_character(motion, "take.bvh", o, &report, motion_name);
  if (stats) *stats = report.fitted.stats;
  return text;
}

BvhExportStats export_bvh(const std::string& path, const Motion& motion,
                          const std::string& motion_name, const std::string& skeleton_path,
                          const BvhExportOptions& options) {
  BvhExportStats stats;
  write_file_atomically(path, export_bvh_text(motion, motion_name, skeleton_path, options, &stats));
  return stats;
}

}  // namespace choreo

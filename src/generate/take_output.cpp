#include "generate/take_output.h"

#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "export/character_export.h"
#include "export/marker_skeleton.h"
#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/io.h"
#include "motion/json_io.h"

namespace choreo {

namespace fs = std::filesystem;

namespace {

bool default_names(const Motion& m) {
  for (int i = 0; i < m.points; ++i)
    if (m.names[i] != "p" + std::to_string(i)) return false;
  return true;
}

// A BVH or GLB of the take: fitted to its own skeleton (a model trained on BVH keeps the
// dancer's), else to the Plug-in-Gait joints of its markers, as `choreo export` does.
std::string encode_take(const Motion& take, const std::string& path, const CharacterOptions& character) {
  take.validate(path);
  if (!is_character_path(path)) return encode_motion(take, format_from_path(path), path);
  if (!take.skeleton && character.skeleton_path.empty()) {
    try {
      (void)joints_from_markers(take, path);
    } catch (const Error& e) {
      throw_bad_argument(fmt::format(
          "{}: {} needs a skeleton, and these takes have none: the model was trained on {} points "
          "without a hierarchy, and they are not Plug-in-Gait markers ({}); write npy or json and "
          "fit a skeleton with `choreo export TAKE OUT.bvh --skeleton SKELETON.bvh`",
          path, is_glb_path(path) ? "glTF" : "BVH",
          take.points, e.what()));
    }
  }
  return encode_character(take, path, character);
}

}  // namespace

bool is_motion_file_path(const std::string& out) {
  if (is_character_path(out)) return true;
  try {
    format_from_path(out);
    return true;
  } catch (const Error&) {
    return false;
  }
}

std::vector<std::string> write_takes(const std::string& out, const std::string& format,
                                     const std::vector<Motion>& takes,
                                     const std::vector<nlohmann::json>& settings,
                                     const CharacterOptions& character) {
  if (takes.size() != settings.size())
    throw_bad_argument("write_takes: one settings entry per take");
  if (takes.empty()) throw_bad_argument("write_takes: no takes to write");
  if (out.empty()) throw_bad_argument("write_takes: out is required (a file or a directory)");
  for (const Motion& t : takes)
    if (t.names != takes[0].names)
      throw_bad_argument("write_takes: the takes differ in their points (one model writes them)");
  std::vector<std::string> paths;
  const bool single = is_motion_file_path(out);
  if (single) {
    const fs::path p(out);
    for (size_t k = 0; k < takes.size(); ++k)
      paths.push_back(takes.size() == 1 ? out
                                        : (p.parent_path() / fmt::format("{}_{:03d}{}", p.stem().string(), k,
                                                                         p.extension().string()))
                                              .string());
  } else {
    const std::string ext = "." + format;
    if (!is_character_path("x" + ext))
      format_from_path("x" + ext);  // throws naming the unknown extension before anything is written
    for (size_t k = 0; k < takes.size(); ++k)
      paths.push_back((fs::path(out) / fmt::format("take_{:03d}{}", k, ext)).string());
  }

  // Everything is encoded first: a take that cannot be written leaves no file behind.
  std::vector<std::string> files;
  for (size_t k = 0; k < takes.size(); ++k) files.push_back(encode_take(takes[k], paths[k], character));
  nlohmann::json index;
  index["shape"] = motion_to_json(takes[0].slice(0, 0));
  index["takes"] = nlohmann::json::array();
  for (size_t k = 0; k < takes.size(); ++k) {
    nlohmann::json e = settings[k];
    e["file"] = fs::path(paths[k]).filename().string();
    e["frames"] = takes[k].frames;
    e["fps"] = as_written(takes[k].fps);
    index["takes"].push_back(e);
  }
  const std::string index_text =
      index.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";

  if (!single) fs::create_directories(out);
  for (size_t k = 0; k < takes.size(); ++k) write_file_atomically(paths[k], files[k]);
  if (!single) {
    write_file_atomically((fs::path(out) / "takes.json").string(), index_text);
  } else if (!is_character_path(out)) {
    const Format f = format_from_path(out);
    if ((f == Format::Npy || f == Format::Csv) && (takes[0].skeleton || !default_names(takes[0])))
      std::cerr << out << ": note: " << (f == Format::Npy ? "NPY" : "CSV") << " holds no skeleton"
                << (f == Format::Npy ? " nor point names" : "")
                << "; .json or .bvh keeps them, and so does an --out directory (its takes.json)\n";
  }
  return paths;
}

}  // namespace choreo

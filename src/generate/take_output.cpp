#include "generate/take_output.h"

#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "export/character_export.h"
#include "export/marker_skeleton.h"
#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo {

namespace fs = std::filesystem;

namespace {

bool default_names(const Motion& m) {
  for (int i = 0; i < m.points; ++i)
    if (m.names[i] != "p" + std::to_string(i)) return false;
  return true;
}

// The take as the file at `path` holds it; a BVH or GLB fitted to its own skeleton (a model
// trained on BVH keeps the dancer's), else to the Plug-in-Gait joints of its markers, as
// `choreo export` does.
std::string encode_file(const Motion& take, const std::string& path,
                        const CharacterOptions& character) {
  take.validate(path);
  const FormatInfo& format = format_info(format_from_path(path, FormatUse::Write));
  if (format.fitted && !take.skeleton && character.skeleton_path.empty()) {
    try {
      (void)joints_from_markers(take, path);
    } catch (const Error& e) {
      throw_bad_argument(fmt::format(
          "{}: {} needs a skeleton, and these takes have none: the model was trained on {} points "
          "without a hierarchy, and they are not Plug-in-Gait markers ({}); write npy or json and "
          "fit a skeleton with `choreo export TAKE OUT.bvh --skeleton SKELETON.bvh`",
          path, format.label, take.points, e.what()));
    }
  }
  return encode_take(take, format.format, path, character);
}

}  // namespace

bool is_motion_file_path(const std::string& out) {
  const FormatInfo* f = find_format_for_path(out);
  return f && f->writable();
}

std::vector<std::string> write_takes(const std::string& out, const std::string& format,
                                     const std::vector<Motion>& takes,
                                     const std::vector<GeneratedTakeRecord>& records,
                                     const CharacterOptions& character) {
  if (takes.size() != records.size()) throw_bad_argument("write_takes: one record per take");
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
    // Throws naming the formats before anything is written.
    const std::string ext = format_info(parse_format(format, FormatUse::Write)).extension;
    for (size_t k = 0; k < takes.size(); ++k)
      paths.push_back((fs::path(out) / fmt::format("take_{:03d}{}", k, ext)).string());
  }

  // Everything is encoded first: a take that cannot be written leaves no file behind.
  std::vector<std::string> files;
  for (size_t k = 0; k < takes.size(); ++k)
    files.push_back(encode_file(takes[k], paths[k], character));
  TakeIndex index;
  index.shape = takes[0].slice(0, 0);
  for (size_t k = 0; k < takes.size(); ++k) {
    GeneratedTakeRecord r = records[k];
    r.file = fs::path(paths[k]).filename().string();
    r.frames = takes[k].frames;
    r.fps = takes[k].fps;
    index.takes.push_back(std::move(r));
  }
  const std::string index_text = encode_take_index(index);

  if (!single) fs::create_directories(out);
  for (size_t k = 0; k < takes.size(); ++k) write_file_atomically(paths[k], files[k]);
  if (!single) {
    write_file_atomically((fs::path(out) / "takes.json").string(), index_text);
  } else {
    const Format f = format_from_path(out, FormatUse::Write);
    if ((f == Format::Npy || f == Format::Csv) && (takes[0].skeleton || !default_names(takes[0])))
      std::cerr << out << ": note: " << format_info(f).label << " holds no skeleton"
                << (f == Format::Npy ? " nor point names" : "")
                << "; .json or .bvh keeps them, and so does an --out directory (its takes.json)\n";
  }
  return paths;
}

}  // namespace choreo

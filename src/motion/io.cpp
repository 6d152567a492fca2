#include "motion/io.h"

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/json_io.h"
#include "motion/limits.h"
#include "motion/presets.h"
#include "motion/take_record.h"

namespace choreo {
namespace fs = std::filesystem;

namespace {
// NPY holds no names, skeleton or rate and CSV no skeleton or rate: a take that generate, vary or
// sample wrote into a directory gets them from the takes.json beside it ("shape", and its entry's
// "fps"). A CSV whose names differ from the shape's was edited since and keeps its own. A
// takes.json that cannot be used is a warning, not an error: the take itself is fine.
void apply_take_index(Motion& m, const std::string& path, Format format,
                      const ReadOptions& options) {
  const std::string index_path = take_index_path(path);
  std::error_code ec;
  if (!fs::is_regular_file(index_path, ec)) return;
  const std::string file = fs::path(path).filename().string();
  auto warn = [&](const std::string& why) {
    std::cerr << index_path << ": warning: " << why << "; reading " << file
              << " without its names and skeleton\n";
  };
  TakeIndex index;
  try {
    index = parse_take_index(read_file(index_path), index_path);
  } catch (const Error& e) {
    std::string why = e.what();  // "PATH: ...": the warning names the path once
    if (why.rfind(index_path + ": ", 0) == 0) why.erase(0, index_path.size() + 2);
    return warn(why);
  }
  const GeneratedTakeRecord* entry = index.find(file);
  if (!entry || !index.shape) return;  // not listed, or written before choreo kept shapes
  const Motion& shape = *index.shape;
  if (shape.points != m.points)
    return warn("its shape has " + std::to_string(shape.points) + " points, " + file + " has " +
                std::to_string(m.points));
  if (format == Format::Npy)
    m.names = shape.names;
  else if (m.names != shape.names)
    return;
  m.skeleton = shape.skeleton;
  m.edges = shape.edges;
  m.up = shape.up;
  m.unit = shape.unit;
  if (options.fps <= 0 && entry->fps && *entry->fps > 0 && *entry->fps < 1e6) m.fps = *entry->fps;
}

}  // namespace

namespace {

// What every reader does after its format's parser: the built-in edges, the invariants.
void finish(Motion& m, const std::string& name, const ReadOptions& options) {
  if (options.apply_presets) apply_matching_preset(m);
  m.validate(name);
}

}  // namespace

Motion read_motion(const std::string& path, const ReadOptions& options) {
  const Format format = format_from_path(path);
  Motion m = format_info(format).parse(read_motion_file(path), path, options);
  if (format == Format::Npy || format == Format::Csv) apply_take_index(m, path, format, options);
  finish(m, path, options);
  return m;
}

Motion parse_motion(std::string_view bytes, const std::string& name, const ReadOptions& options) {
  Motion m = format_info(format_from_path(name)).parse(bytes, name, options);
  finish(m, name, options);
  return m;
}

std::string encode_motion(const Motion& motion, Format format, const std::string& name) {
  const FormatInfo& info = format_info(format);
  if (!info.encode)
    throw_bad_argument(name + ": " + info.label +
                       " output needs joint rotations; use `choreo export` (it fits a skeleton to "
                       "the positions)");
  return info.encode(motion);
}

void write_motion(const std::string& path, const Motion& motion) {
  motion.validate(path);
  write_file_atomically(path,
                        encode_motion(motion, format_from_path(path, FormatUse::Write), path));
}

std::vector<std::string> expand_motion_paths(const std::vector<std::string>& paths) {
  std::vector<std::string> out;
  auto readable = [](const fs::path& p) {
    const FormatInfo* f = find_format_for_path(p.string());
    return f && f->readable();
  };
  for (const auto& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<std::string> found;
      try {
        for (auto& entry : fs::recursive_directory_iterator(p))
          // takes.json is the index `generate`/`vary`/`sample` write beside their takes.
          if (entry.is_regular_file() && readable(entry.path()) &&
              entry.path().filename() != "takes.json")
            found.push_back(entry.path().string());
      } catch (const fs::filesystem_error& e) {
        throw_io(p, std::string("cannot list the directory: ") + e.code().message());
      }
      if (found.empty())
        throw_bad_input(p, "directory holds no " + format_extensions(FormatUse::Read) + " file");
      std::sort(found.begin(), found.end());
      out.insert(out.end(), found.begin(), found.end());
    } else if (fs::exists(p, ec)) {
      out.push_back(p);
    } else {
      throw_io(p, "no such file or directory");
    }
  }
  return out;
}

}  // namespace choreo

#include "motion/formats.h"

#include <cctype>
#include <filesystem>

#include "motion/bvh.h"
#include "motion/c3d.h"
#include "motion/csv.h"
#include "motion/error.h"
#include "motion/json_io.h"
#include "motion/npy.h"

namespace choreo {

namespace {

std::string encode_c3d_default(const Motion& motion) { return encode_c3d(motion); }

// BVH is sent as application/octet-stream, not text/plain, so that a browser saves it rather
// than showing it. Built on first use: CLI11 options may be declared from static initialisers.
const std::vector<FormatInfo>& table() {
  static const std::vector<FormatInfo> rows = {
      {Format::Bvh, "bvh", ".bvh", "BVH", "application/octet-stream",
       "Biovision hierarchy: a skeleton's joint rotations (Blender, MotionBuilder); written by "
       "fitting rotations to the positions",
       parse_bvh, nullptr, /*fitted=*/true},
      {Format::Glb, "glb", ".glb", "glTF", "model/gltf-binary",
       "glTF binary: a rigged figure for three.js, Blender, Godot, Unity and Unreal; written by "
       "fitting rotations to the positions, not read",
       nullptr, nullptr, /*fitted=*/true},
      {Format::C3d, "c3d", ".c3d", "C3D", "application/octet-stream",
       "C3D: marker positions as Vicon and biomechanics tools store them", parse_c3d,
       encode_c3d_default, /*fitted=*/false},
      {Format::Npy, "npy", ".npy", "NPY", "application/octet-stream",
       "NumPy array (frames, points, 3): positions only, no names, skeleton or frame rate",
       parse_npy, encode_npy, /*fitted=*/false},
      {Format::Json, "json", ".json", "JSON", "application/json",
       "choreo's JSON: positions with names, edges, skeleton, up axis and unit (also reads the "
       "paper's bare arrays)",
       parse_json_motion, encode_json, /*fitted=*/false},
      {Format::Csv, "csv", ".csv", "CSV", "text/csv",
       "One row per frame of NAME_x, NAME_y, NAME_z columns, as mocap software exports", parse_csv,
       encode_csv, /*fitted=*/false},
  };
  return rows;
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

template <class Field>
std::string join(FormatUse use, std::string_view separator, std::string_view last, Field field) {
  const std::vector<const FormatInfo*> rows = formats_for(use);
  std::string out;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (i > 0) out += i + 1 == rows.size() ? last : separator;
    out += field(*rows[i]);
  }
  return out;
}

const char* verb(FormatUse use) { return use == FormatUse::Read ? "read" : "written"; }

}  // namespace

bool allows(const FormatInfo& f, FormatUse use) {
  switch (use) {
    case FormatUse::Read:
      return f.readable();
    case FormatUse::Write:
      return f.writable();
    case FormatUse::WritePositions:
      return f.encode != nullptr;
    case FormatUse::WriteFitted:
      return f.fitted;
    case FormatUse::Any:
      return true;
  }
  return false;
}

const std::vector<FormatInfo>& formats() { return table(); }

std::vector<const FormatInfo*> formats_for(FormatUse use) {
  std::vector<const FormatInfo*> out;
  for (const FormatInfo& f : table())
    if (allows(f, use)) out.push_back(&f);
  return out;
}

const FormatInfo& format_info(Format format) {
  for (const FormatInfo& f : table())
    if (f.format == format) return f;
  throw_bad_argument("format " + std::to_string(int(format)) + " has no row in the format table");
}

const char* to_string(Format format) { return format_info(format).name; }

const FormatInfo* find_format(std::string_view name) {
  for (const FormatInfo& f : table())
    if (name == f.name) return &f;
  return nullptr;
}

const FormatInfo* find_format_for_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  for (const FormatInfo& f : table())
    if (ext == f.extension) return &f;
  return nullptr;
}

std::string format_names(FormatUse use, std::string_view separator, std::string_view last) {
  return join(use, separator, last, [](const FormatInfo& f) { return f.name; });
}

std::string format_extensions(FormatUse use, std::string_view separator, std::string_view last) {
  return join(use, separator, last, [](const FormatInfo& f) { return f.extension; });
}

Format format_from_path(const std::string& path, FormatUse use) {
  const FormatInfo* f = find_format_for_path(path);
  if (!f)
    throw_bad_argument(path + ": unknown file type '" + lower_extension(path) + "', expected " +
                       format_extensions(use));
  if (!allows(*f, use))
    throw_bad_argument(path + ": " + f->label + " files are not " + verb(use) + " here, expected " +
                       format_extensions(use));
  return f->format;
}

Format parse_format(const std::string& name, FormatUse use) {
  const FormatInfo* f = find_format(name);
  if (!f) throw_bad_argument("unknown format '" + name + "', expected " + format_names(use));
  if (!allows(*f, use))
    throw_bad_argument("format '" + name + "' is not " + verb(use) + " here, expected " +
                       format_names(use));
  return f->format;
}

}  // namespace choreo

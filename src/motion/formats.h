// The one table of take formats (like ninja's table of tools): per format its name, extension,
// the content type of a download, what it is, and the functions that read and write it. The
// readers and writers (motion/io.h), the CLI's --format checks and help, the studio's
// /api/formats and through it the web page's menus, and every message that lists formats read
// this table, so adding a format is one row in formats.cpp.
//
//   for (const FormatInfo* f : formats_for(FormatUse::Read)) std::puts(f->extension);
//   const Format f = format_from_path("take.c3d");          // Format::C3d
//   std::string names = format_names(FormatUse::Write);     // "bvh, glb, c3d, npy, json or csv"
//
// BVH and GLB are written with joint rotations fitted to the positions, which export/ owns
// (above this layer): their rows are `fitted` and have no encoder here; encode_take in
// export/character_export.h writes every writable format, these two included.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "motion/motion.h"
#include "motion/read_options.h"

namespace choreo {

enum class Format { Bvh, Glb, C3d, Npy, Json, Csv };

struct FormatInfo {
  Format format;
  const char* name;          // "bvh": --format's word, the studio's ?format=
  const char* extension;     // ".bvh" (matched in any case)
  const char* label;         // "BVH", "glTF": how messages call it
  const char* content_type;  // of a studio download
  const char* description;   // one line, for help and the studio
  // Bytes -> Motion before the presets and the checks every reader shares; null: not read.
  Motion (*parse)(std::string_view bytes, const std::string& name, const ReadOptions& options);
  // Motion -> bytes as they are; null for the fitted formats.
  std::string (*encode)(const Motion& motion);
  bool fitted;  // written as one figure's joint rotations fitted to the positions (export/)

  bool readable() const { return parse != nullptr; }
  bool writable() const { return encode != nullptr || fitted; }
};

// What a caller does with a format, for the lookups and lists below.
enum class FormatUse {
  Read,
  Write,           // every writable format (export/'s encode_take)
  WritePositions,  // written as they are, without a fit (motion/io.h's encode_motion)
  WriteFitted,     // BVH and GLB
  Any,
};
bool allows(const FormatInfo& format, FormatUse use);

// Every row, in the order lists and menus show them.
const std::vector<FormatInfo>& formats();
std::vector<const FormatInfo*> formats_for(FormatUse use);
const FormatInfo& format_info(Format format);
const char* to_string(Format format);  // its name

// The row named `name` ("bvh"), or the one whose extension `path` has; null when none.
const FormatInfo* find_format(std::string_view name);
const FormatInfo* find_format_for_path(const std::string& path);

// The names ("bvh, c3d, npy, json or csv") or extensions (".bvh ...") of the formats `use`
// allows, joined by `separator` and, before the last, `last`: for messages and help text.
std::string format_names(FormatUse use, std::string_view separator = ", ",
                         std::string_view last = " or ");
std::string format_extensions(FormatUse use, std::string_view separator = ", ",
                              std::string_view last = " or ");

// The format of `path` by its extension, or of a name ("c3d"); throws (BadArgument) naming the
// formats `use` allows when there is none, or when that format cannot be used so.
Format format_from_path(const std::string& path, FormatUse use = FormatUse::Read);
Format parse_format(const std::string& name, FormatUse use = FormatUse::Read);

}  // namespace choreo

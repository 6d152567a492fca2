// Where generated takes go: `--out FILE.ext` writes that format (several takes become
// FILE_000.ext, FILE_001.ext, ...), `--out DIR` writes DIR/take_000.npy ... (or --format) plus a
// takes.json listing each take's record (motion/take_record.h: what made it, the model, seed, σ,
// temperature, source, start frame), which `choreo eval-motion` reads back. Torch-free.
//
// Every take keeps the model's point names, skeleton, edges, up axis and unit (the Model's
// like()): JSON stores them itself; takes.json holds them as "shape", a choreo-motion JSON
// object without frames, which read_motion applies to the NPY and CSV takes beside it (see
// motion/io.h); BVH is fitted to the skeleton (export/bvh_export.h), or to the Plug-in-Gait
// joints of a marker model, and names its joints as the dancer's file did.
#pragma once

#include <string>
#include <vector>

#include "export/character_export.h"
#include "motion/motion.h"
#include "motion/take_record.h"

namespace choreo {

// Writes every take (each file atomically) and returns the paths written. `records[k]` is
// take k's takes.json entry (its file, frames and fps are filled in); `format` is a writable
// format's name (motion/formats.h: "npy", "bvh", ...) used for directories. Every file is
// encoded before the first is written (BVH and GLB fitted with `character`'s rig and mesh), so
// bad input (an unknown format, records and takes that differ in count, BVH for takes without
// a skeleton) throws choreo::Error with nothing written.
std::vector<std::string> write_takes(const std::string& out, const std::string& format,
                                     const std::vector<Motion>& takes,
                                     const std::vector<GeneratedTakeRecord>& records,
                                     const CharacterOptions& character = {});

// True when `out` names a file of a writable format (by extension).
bool is_motion_file_path(const std::string& out);

}  // namespace choreo

// The sizes choreo accepts from a file, in one place. Every importer checks what a header or a
// count claims against these (and against the bytes actually present) BEFORE it allocates, so a
// corrupt or hostile file ends in a choreo::Error naming the file and the limit, never in an
// out-of-memory kill, a bad_alloc or a stack overflow. The limits are far above any real take
// (a 2-hour take at 120 fps is 864,000 frames; the largest marker sets have a few hundred points).
// Channel counts follow from the point limits: a BVH joint has at most 6 distinct channels, a C3D
// frame record is sized by its point count, an NPY array's channels by the bytes present.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

#include "motion/atomic_file.h"
#include "motion/error.h"

namespace choreo {

constexpr uint64_t kMaxFileBytes = uint64_t(4) << 30;       // 4 GiB per motion file
constexpr uint64_t kMaxFrames = 10'000'000;                 // ~23 hours at 120 fps
constexpr uint64_t kMaxPoints = 100'000;                    // joints or markers per take
constexpr uint64_t kMaxPositionBytes = uint64_t(2) << 30;  // frames × points × 3 float32
constexpr uint64_t kMaxCsvColumns = 5 * kMaxPoints + 1;     // xyz (+ residual...) per point
constexpr size_t kMaxBvhDepth = 256;                        // nested JOINT blocks
constexpr size_t kMaxJsonDepth = 64;                        // nested JSON arrays/objects

namespace limits_detail {
inline std::string with_commas(uint64_t v) {
  std::string digits = std::to_string(v), out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}
}  // namespace limits_detail

// "take.bvh: 20,000,000 frames exceeds choreo's limit of 10,000,000 frames"
[[noreturn]] inline void throw_limit(const std::string& file, const std::string& what,
                                     uint64_t value, uint64_t limit, const std::string& unit) {
  throw_bad_input(file, limits_detail::with_commas(value) + " " + unit +
                            (what.empty() ? "" : " " + what) + " exceeds choreo's limit of " +
                            limits_detail::with_commas(limit) + " " + unit);
}

// Throws when `count` is above `limit`; `what` says where the count came from ("declared by
// 'Frames:'"), `unit` what it counts ("frames").
inline void check_limit(const std::string& file, uint64_t count, uint64_t limit,
                        const std::string& unit, const std::string& what = "") {
  if (count > limit) throw_limit(file, what, count, limit, unit);
}

// The frame and point counts of a Motion about to be allocated, and their product.
inline void check_motion_size(const std::string& file, uint64_t frames, uint64_t points) {
  check_limit(file, frames, kMaxFrames, "frames");
  check_limit(file, points, kMaxPoints, "points");
  const uint64_t bytes = frames * points * 3 * sizeof(float);  // < 2^64 by the two checks
  if (bytes > kMaxPositionBytes)
    throw_bad_input(file, limits_detail::with_commas(frames) + " frames × " +
                              limits_detail::with_commas(points) + " points need " +
                              limits_detail::with_commas(bytes) +
                              " bytes of positions, more than choreo's limit of " +
                              limits_detail::with_commas(kMaxPositionBytes) + " bytes");
}

// read_file() with the file-size limit checked first (the size is known before any read).
inline std::string read_motion_file(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxFileBytes)
    throw_io(path, "is " + limits_detail::with_commas(size) +
                       " bytes, more than choreo's limit of " +
                       limits_detail::with_commas(kMaxFileBytes) + " bytes for a motion file");
  return read_file(path);  // reports the missing file, the directory, the read error
}

// nlohmann's parser is iterative, but printing and walking a parsed value recurse (dump() of
// 60,000 nested arrays overflows the stack); a pre-scan (strings skipped) rejects deeper nesting
// with the byte where it happens. `base` is the text's offset in the file, for the message.
inline void check_json_depth(std::string_view text, const std::string& file,
                             size_t max_depth = kMaxJsonDepth, uint64_t base = 0) {
  size_t depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth)
        throw_at_byte(file, base + i,
                      "JSON nests deeper than " + std::to_string(max_depth) +
                          " levels (choreo's limit)");
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

}  // namespace choreo

// Shared by the libFuzzer targets: what counts as a finding. An importer may reject any input
// with choreo::Error; everything else (another exception, a sanitizer report, a crash, an
// allocation over -malloc_limit_mb) is a bug. A motion that was accepted must also pass
// Motion::validate and, where the format has a writer, survive a write and a re-read with the
// same frame and point counts (a writer must never emit what its own reader rejects).
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "motion/error.h"
#include "motion/motion.h"
#include "motion/presets.h"

namespace choreo::fuzz {

inline std::string_view as_text(const uint8_t* data, size_t size) {
  return std::string_view(reinterpret_cast<const char*>(data), size);
}

[[noreturn]] inline void finding(const char* what) {
  std::fprintf(stderr, "FUZZ FINDING: %s\n", what);
  std::abort();
}

// What read_motion does after a format's reader: presets, then the consistency check.
inline void accept(Motion& m, const std::string& name) {
  apply_matching_preset(m);
  m.validate(name);
}

// `encode` writes m; `parse` reads the bytes back. The writer may refuse (choreo::Error, e.g. a
// name CSV cannot hold), but what it writes must read back with the same counts.
template <typename Encode, typename Parse>
void round_trip(const Motion& m, Encode&& encode, Parse&& parse) {
  std::string bytes;
  try {
    bytes = encode(m);
  } catch (const Error&) {
    return;
  }
  Motion back;
  try {
    back = parse(bytes);
  } catch (const Error& e) {
    std::fprintf(stderr, "re-read failed: %s\n", e.what());
    finding("the writer produced bytes its own reader rejects");
  }
  if (back.frames != m.frames || back.points != m.points)
    finding("a write + re-read changed the frame or point count");
}

}  // namespace choreo::fuzz

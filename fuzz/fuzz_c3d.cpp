// libFuzzer target: parse_c3d on arbitrary bytes, then encode_c3d + parse_c3d of what it read.
#include <iostream>

#include "fuzz_common.h"
#include "motion/c3d.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::cerr.setstate(std::ios::failbit);  // the reader's header-vs-parameter warnings
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace choreo;
  try {
    Motion m = parse_c3d(fuzz::as_text(data, size), "fuzz.c3d");
    fuzz::accept(m, "fuzz.c3d");
    fuzz::round_trip(
        m, [](const Motion& x) { return encode_c3d(x); },
        [](const std::string& b) { return parse_c3d(b, "fuzz-out.c3d"); });
  } catch (const Error&) {
  }
  return 0;
}

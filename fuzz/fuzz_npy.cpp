// libFuzzer target: parse_npy on arbitrary bytes in the layouts a user can pick, then
// encode_npy + parse_npy of what it read.
#include "fuzz_common.h"
#include "motion/npy.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace choreo;
  const std::string_view bytes = fuzz::as_text(data, size);
  for (const char* layout : {"auto", "points-frames-xyz"}) {
    ReadOptions options;
    options.npy_layout = layout;
    try {
      Motion m = parse_npy(bytes, "fuzz.npy", options);
      fuzz::accept(m, "fuzz.npy");
      fuzz::round_trip(
          m, [](const Motion& x) { return encode_npy(x); },
          [](const std::string& b) {
            ReadOptions o;
            o.npy_layout = "frames-points-xyz";  // what encode_npy writes
            return parse_npy(b, "fuzz-out.npy", o);
          });
    } catch (const Error&) {
    }
  }
  return 0;
}

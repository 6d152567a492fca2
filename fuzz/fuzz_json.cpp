// libFuzzer target: parse_json_motion on arbitrary text (bare web layout and choreo object),
// then encode_json + parse_json_motion of what it read.
#include "fuzz_common.h"
#include "motion/json_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace choreo;
  try {
    Motion m = parse_json_motion(fuzz::as_text(data, size), "fuzz.json");
    fuzz::accept(m, "fuzz.json");
    fuzz::round_trip(
        m, [](const Motion& x) { return encode_json(x); },
        [](const std::string& b) { return parse_json_motion(b, "fuzz-out.json"); });
  } catch (const Error&) {
  }
  return 0;
}

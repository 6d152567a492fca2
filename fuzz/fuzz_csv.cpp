// libFuzzer target: parse_csv on arbitrary text, then encode_csv + parse_csv of what it read.
#include "fuzz_common.h"
#include "motion/csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace choreo;
  try {
    Motion m = parse_csv(fuzz::as_text(data, size), "fuzz.csv");
    fuzz::accept(m, "fuzz.csv");
    fuzz::round_trip(
        m, [](const Motion& x) { return encode_csv(x); },
        [](const std::string& b) { return parse_csv(b, "fuzz-out.csv"); });
  } catch (const Error&) {
  }
  return 0;
}

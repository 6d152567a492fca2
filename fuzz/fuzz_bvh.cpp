// libFuzzer target: parse_bvh on arbitrary text, with and without End Sites as points.
#include "fuzz_common.h"
#include "motion/bvh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace choreo;
  const std::string_view text = fuzz::as_text(data, size);
  for (bool end_sites : {false, true}) {
    ReadOptions options;
    options.bvh_end_sites = end_sites;
    try {
      Motion m = parse_bvh(text, "fuzz.bvh", options);
      fuzz::accept(m, "fuzz.bvh");
    } catch (const Error&) {
    }
  }
  return 0;
}

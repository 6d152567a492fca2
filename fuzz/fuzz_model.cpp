// libFuzzer target: the model-file loader. read_model_file / read_model_info take a path, so
// each input is written to one scratch file per process first; then the metadata is described
// (what `choreo info` prints) and read into a ModelMeta (what loading a model does before
// LibTorch sees the weights).
#include <unistd.h>

#include <fstream>

#include "fuzz_common.h"
#include "models/model_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace choreo;
  static const std::string path = "/tmp/choreo-fuzz-model-" + std::to_string(getpid()) + ".choreo";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  try {
    ModelInfo info = read_model_info(path);
    (void)describe_model(info);
  } catch (const Error&) {
  }
  try {
    ModelFile file = read_model_file(path);
    ModelMeta meta = model_meta_from_json(file.meta, path);
    meta.shape.validate(path);
  } catch (const Error&) {
  }
  return 0;
}

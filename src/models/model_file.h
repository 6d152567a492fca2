// The on-disk model: ONE self-describing file per model, so that `choreo generate --model M`
// needs nothing else. Torch-free: `choreo info` and the studio read the metadata without
// LibTorch. Layout (all integers little-endian):
//
//   bytes 0..7    magic "CHOREOMD"
//   u32           format version (kModelFormatVersion)
//   u32           reserved (0)
//   u64 x 3       sizes of: metadata JSON, weights, optimizer state
//   ...           metadata JSON (UTF-8), weights (torch archive), optimizer state (torch archive)
//
// The metadata holds: family, options, pipeline state, PCA, point names, edges, skeleton, fps,
// up, unit, a fingerprint of the training data, the training history and the choreo version.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace choreo {

constexpr char kModelMagic[9] = "CHOREOMD";
constexpr uint32_t kModelFormatVersion = 1;
constexpr const char* kChoreoVersion = "0.2.1";
// The training recipe written into meta["recipe"]: "v2" = ELBO VAE, self-fed RNN, augmented pose
// AE, stored body and seed frames. Files without the key were made by "v1" (choreo 0.1).
constexpr const char* kRecipe = "v2";

struct ModelFile {
  nlohmann::json meta;
  std::string weights;    // torch::serialize::OutputArchive bytes
  std::string optimizer;  // optimizer state (for --resume); may be empty
};

// Summary read from the header and metadata only.
struct ModelInfo {
  uint32_t format_version = 0;
  uint64_t weight_bytes = 0;
  uint64_t optimizer_bytes = 0;
  nlohmann::json meta;
};

// Writes atomically (temporary file + rename).
void write_model_file(const std::string& path, const ModelFile& file);
// Throws choreo::Error (BadInput) with messages such as
//   "m.choreo: not a choreo model file (bad magic)"
//   "m.choreo: truncated: metadata says 1234 bytes of weights, file has 100"
//   "m.choreo: written by format version 3, this choreo reads up to 1"
ModelFile read_model_file(const std::string& path);
ModelInfo read_model_info(const std::string& path);

// A human-readable multi-line summary of the metadata (what `choreo info` prints).
std::string describe_model(const ModelInfo& info);

}  // namespace choreo

namespace choreo {
struct Motion;
// The "shape" of the training data without its frames: names, edges, skeleton, fps, up, unit.
// Stored in the metadata so generated motion is written with the original skeleton.
nlohmann::json motion_shape_to_json(const Motion& like);
Motion motion_shape_from_json(const nlohmann::json& j, const std::string& path);
}  // namespace choreo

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
// The metadata is a JSON object; ModelMeta below is its one typed form. The trainer fills a
// ModelMeta and writes to_json(meta); every reader (Model::load, --resume) goes through
// model_meta_from_json, which also fills in what files of older choreo versions lack.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "models/options.h"
#include "motion/motion.h"
#include "preprocess/body.h"
#include "preprocess/pca.h"
#include "preprocess/pipeline.h"
#include "preprocess/placement.h"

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

// A human-readable multi-line summary of the metadata (what `choreo info` prints). Reads the
// raw JSON, so that it describes whatever a damaged or foreign file holds.
std::string describe_model(const ModelInfo& info);

// Where a sequence VAE's training phrases lie in its latent space, per unit (Z values each):
// generation measures σ in these units (see train/trainer.cpp).
struct LatentStats {
  std::vector<float> mean;    // the mean of μ
  std::vector<float> std;     // the spread of z: μ's spread and the posterior's variance
  std::vector<float> mu_std;  // the spread of μ alone (files before choreo 0.2.1: = std)
  int active_units = 0;       // units whose μ varies (std of μ > 0.01)
  long long phrases = 0;      // training phrases measured
};

// The training run so far: what --resume continues and `choreo info` shows.
struct TrainingRecord {
  long long step = 0, total_steps = 0, steps_per_epoch = 0;
  double loss = 0.0;
  double val_loss = -1.0, best_val_loss = -1.0;  // -1: not measured yet
  long long best_step = 0;                       // 0: no best yet
  double seconds = 0.0;
  long long train_windows = 0, val_windows = 0;
  std::string device;
  int threads = 0;
  std::string threads_reason;
  nlohmann::json history = nlohmann::json::array();  // one record per validation
};

// Everything the metadata block holds, typed. Defaults are what a file of choreo 0.1 implies.
struct ModelMeta {
  std::string choreo_version = kChoreoVersion;
  std::string recipe = kRecipe;  // "v1" when read from a file without the key
  ModelOptions options;          // options.family is the model's family
  PipelineState pipeline;
  std::optional<Pca> pca;        // an RNN trained with --pca
  Motion shape;                  // zero frames: names, edges, skeleton, fps, up, unit
  BodyModel body;                // empty before choreo 0.2
  Placement placement;           // RNNs since choreo 0.2.1; empty otherwise
  // A stretch of real training frames, canonical (seed_rows, points*3): where unprompted
  // generation starts, so that it never needs the training files again. Empty before 0.2.
  std::vector<float> seed_frames;
  int seed_rows = 0;
  // A travelling RNN (LstmMdnOptions::travel_velocity), "travel": {"point", "gain", "max_step",
  // "seed_steps"}: the point whose steps it proposes (-1, the frames' centre; preprocess/
  // pipeline.h, travel_steps), the gain its two step channels were trained at (train/corpus.h,
  // fit_step_gain), the longest step generation keeps (the 99.9th percentile of the training
  // steps' lengths, canonical; 0: any) and the seed frames' own steps, (seed_rows, 2) canonical
  // before the gain. 0, -1, 0 and empty otherwise.
  float travel_gain = 0.0f;
  int travel_point = -1;
  float travel_max_step = 0.0f;
  std::vector<float> seed_steps;
  std::optional<LatentStats> latent_stats;  // sequence VAEs since choreo 0.2
  // An RNN's own σ scale and noise time, fitted when it was trained (generate/sigma_fit.h):
  // "sampling": {"sigma_scale", "speed_ratio", "noise_seconds", "jerk_ratio"}. Unset for other
  // families and older files; files written before 2026-12-22 store no noise time.
  std::optional<float> sigma_scale;
  double sigma_speed_ratio = 0.0;  // what the fit measured at that scale
  std::optional<float> noise_seconds;
  double sigma_jerk_ratio = 0.0;
  // The training data: {"files": [{"path", "bytes", "frames"}], "frames", "fingerprint"}
  // (train/corpus.h). A record, never read back as a path to open.
  nlohmann::json data = nlohmann::json::object();
  TrainingRecord training;

  int points() const { return shape.points; }
  bool travels() const { return options.family == Family::Rnn && options.rnn.travel_velocity; }
  // The network's inputs and outputs: the pose (PCA codes or points * 3), and two centre-step
  // channels for a travelling RNN.
  int model_dims() const { return (pca ? pca->components : shape.points * 3) + (travels() ? 2 : 0); }
};

// The metadata block of a model file.
nlohmann::json to_json(const ModelMeta& meta);
// Throws choreo::Error (BadInput) naming `path`: "metadata lacks 'options', 'pipeline' or
// 'shape'", "bad metadata: ...", "metadata says 40 model dims, the PCA/points give 45",
// "seed_frames rows have 42 values, expected 45", a bad bone, a bad latent_stats size.
ModelMeta model_meta_from_json(const nlohmann::json& j, const std::string& path);

// The "shape" of the training data without its frames: names, edges, skeleton, fps, up, unit.
// Stored in the metadata so generated motion is written with the original skeleton.
nlohmann::json motion_shape_to_json(const Motion& like);
Motion motion_shape_from_json(const nlohmann::json& j, const std::string& path);
}  // namespace choreo

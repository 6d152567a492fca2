// The training data prepared once: every take read, fitted through the preprocessing pipeline
// and concatenated into one (rows, D) float array, with the take boundaries and a fingerprint
// of the files. Torch-free; the trainer turns `data` into one tensor and batches by index.
#pragma once

#include <atomic>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "motion/io.h"
#include "motion/motion.h"
#include "preprocess/pipeline.h"

namespace choreo {

struct Corpus {
  std::vector<std::string> files;
  std::vector<int> frames_per_take;
  std::vector<long long> offsets;  // first row of each take in `data`
  int points = 0;
  int dims = 0;                    // points * 3
  long long rows = 0;
  std::vector<float> data;         // (rows, dims) canonical coordinates
  std::vector<FrameTransform> transforms;  // (rows) what apply_pipeline took off each frame
  PipelineState pipeline;
  Motion like;                     // zero frames: names, edges, skeleton, fps, up, unit
  // {"files": [{"path", "bytes", "frames"}], "frames": N, "fingerprint": "fnv1a64:..."}
  nlohmann::json fingerprint;
};

// Reads every motion file under `paths`; fits the pipeline on them unless `fitted` is given (a
// resumed or evaluated model keeps its own). Throws choreo::Error naming the offending file.
// `stop` (Ctrl-C while a large corpus is read) is looked at after every take: once set, the
// corpus comes back at once, incomplete (the caller checks the flag).
Corpus load_corpus(const std::vector<std::string>& paths, const ReadOptions& read,
                   const PipelineOptions& pipeline, const PipelineState* fitted = nullptr,
                   const std::atomic<bool>* stop = nullptr);

// travel_steps (preprocess/pipeline.h) of every take, one after another: (rows, 2).
std::vector<float> corpus_travel_steps(const Corpus& corpus, int point);

// The 99.9th percentile of the steps' lengths: the longest step a dancer takes, glitches left out.
float longest_step(const std::vector<float>& steps);

// The gain that makes the centre's steps as hard to foresee as the pose: the RMS change of the
// step from one frame to the next equals the RMS second difference of the pose coordinates,
// so that the mixture's σ (one per component) fits both. 1 where either does not move.
float fit_step_gain(const Corpus& corpus, const std::vector<float>& steps);

}  // namespace choreo

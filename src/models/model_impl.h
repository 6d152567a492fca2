// What a loaded Model holds; internal to choreo_ml (LibTorch). Evaluation reads it directly to
// run batched forward passes.
#pragma once

#include <torch/torch.h>

#include <nlohmann/json.hpp>
#include <optional>

#include "models/model.h"
#include "models/network.h"
#include "preprocess/placement.h"

namespace choreo {

struct Model::Impl {
  std::string path;
  nlohmann::json meta;
  ModelOptions options;
  PipelineState pipeline;
  std::optional<Pca> pca;
  BodyModel body;  // empty for models trained before bodies were stored
  Placement placement;  // RNNs trained since choreo 0.2.1; empty otherwise
  Motion like;
  Network net;
  torch::Device device{torch::kCPU};
  int points = 0;
  int dims = 0;  // points * 3
};

// (rows, D) canonical -> (rows, model dims) on the model's device (PCA applied for a PCA RNN).
torch::Tensor to_model_space(const Model::Impl& m, const float* frames, int rows);
// (rows, model dims) -> (rows, D) canonical floats.
std::vector<float> from_model_space(const Model::Impl& m, const torch::Tensor& x);

}  // namespace choreo

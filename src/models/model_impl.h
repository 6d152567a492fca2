// What a loaded Model holds; internal to choreo_ml (LibTorch). Evaluation and the training
// tests reach it through ModelInternals to run batched forward passes; generation goes through
// the facade (models/model.h).
#pragma once

#include <torch/torch.h>

#include <memory>
#include <mutex>

#include "models/lstm_decode.h"
#include "models/model.h"
#include "models/network.h"

namespace choreo {

struct Model::Impl {
  std::string path;
  ModelMeta meta;  // options, pipeline, PCA, shape (`like`), body, placement, seed frames
  Network net;
  torch::Device device{torch::kCPU};
  int points = 0;
  int dims = 0;  // points * 3
  // The LSTM sequence VAE's inference decoder (models/lstm_decode.h), built on the first
  // decode_phrase: a copy of the weights, so it assumes they no longer change (a loaded model).
  mutable std::once_flag fast_decoder_once;
  mutable std::unique_ptr<LstmVaeDecoder> fast_decoder;
};

// The one door to a Model's internals, for code inside choreo_ml that needs the network itself.
struct ModelInternals {
  using Impl = Model::Impl;
  static const Impl& of(const Model& model) { return *model.impl_; }
  static Model make(std::unique_ptr<Impl> impl) { return Model(std::move(impl)); }
};
using ModelImpl = ModelInternals::Impl;

// (rows, D) canonical -> (rows, model dims) on the model's device (PCA applied for a PCA RNN;
// a travelling RNN's centre steps, (rows, 2) canonical, follow times its gain, 0 when null).
torch::Tensor to_model_space(const ModelImpl& m, const float* frames, int rows,
                             const float* steps = nullptr);
// (rows, model dims) -> (rows, D) canonical floats (a travelling RNN's steps dropped).
std::vector<float> from_model_space(const ModelImpl& m, const torch::Tensor& x);

}  // namespace choreo

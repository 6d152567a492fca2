// Stages 1 and 2 of training (train/trainer.cpp reads them in order): what to train, fresh or
// resumed, and the takes read once into the one tensor the loop gathers its windows from, with
// what the model file keeps of them. Internal to choreo_ml (LibTorch).
#pragma once

#include <torch/torch.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "models/model_file.h"
#include "preprocess/body.h"
#include "preprocess/pca.h"
#include "preprocess/placement.h"
#include "preprocess/windows.h"
#include "train/corpus.h"
#include "train/families/family_training.h"
#include "train/losses.h"
#include "train/trainer.h"

namespace choreo {

struct ResumedRun {
  bool active = false;
  ModelFile file;
  ModelMeta meta;  // the metadata of the file being resumed
};

// The request's own checks (out, data, threads, time budget), before anything is read.
void check_train_request(const TrainRequest& req);
// Fresh options, or everything but the run's length from the file being resumed (read into
// `resumed`); validated, and an RNN's travel turned off where its options clash with it.
ModelOptions options_to_train(const TrainRequest& req, ResumedRun& resumed,
                              const std::function<void(const std::string&)>& log);

struct TrainingData {
  Corpus corpus;  // its frames released once they are in `data`
  TrainingWindows shape;
  WindowSplit split;
  std::vector<Window> val_windows;
  long long train_frames = 0;
  // What goes into the model file so that generation never needs the training files again:
  // the dancer's bones, a stretch of real frames to start from, where it stands.
  BodyModel body;
  Placement placement;
  std::vector<float> seed_frames;  // (seed_rows, D)
  std::vector<float> seed_steps;   // (seed_rows, 2), a travelling RNN's
  int seed_rows = 0;
  std::optional<Pca> pca;
  std::optional<float> travel_gain;  // a travelling RNN's, with the point and longest step
  int travel_at = -1;
  float travel_max = 0.0f;
  // How far and how smoothly the dancer's points move per frame (a self-feeding family's σ fit).
  double dancer_step = 0.0, dancer_jerk = 0.0;
  LossSetup setup;
  torch::Tensor data;  // (rows, model dims) on the device
  torch::Tensor train_starts, val_starts;
};

// The data of a run: options may change (centring for a travelling RNN, the quick VAE's facing,
// mirror images without point names) and are what the model then stores. Null when a stop came
// while the takes were read (nothing is written then).
std::optional<TrainingData> prepare_training_data(const TrainRequest& req, ModelOptions& options,
                                                  const ResumedRun& resumed,
                                                  const TrainCallbacks& cb,
                                                  const torch::Device& device,
                                                  const std::function<void(const std::string&)>& log);

}  // namespace choreo

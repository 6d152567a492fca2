// The second half of a family's descriptor (the first, its name and summary, is models/family.h):
// everything the trainer and evaluation need to know about a family, so that neither of them
// names one. Each family fills one FamilyTraining in its own file here (rnn.cpp, pose_ae.cpp,
// seq_vae.cpp): its hyper-parameters, its windows, its losses, its held-out score and what it
// stores beside its weights. Internal to choreo_ml (LibTorch).
//
// Adding a family (docs/architecture.md lists every file): its row in models/family.h, its
// options struct and settings rows (models/options.*), its network (models/, and a member of
// Network), its file here and its entry in families.cpp.
#pragma once

#include <torch/torch.h>

#include <optional>

#include "models/model_file.h"
#include "models/model_impl.h"
#include "models/network.h"
#include "train/losses.h"

namespace choreo {

// The windows a family trains and is validated on, in frames.
struct TrainingWindows {
  int length = 1, stride = 1;          // training: frames a window reads, spacing of the starts
  int val_length = 1, val_stride = 1;  // validation, and evaluate_model's held-out windows
};

// What one batch of held-out windows adds to evaluate_model's sums.
struct EvalSums {
  double point_error = 0.0;          // Σ of per-point distances, canonical
  double encoder_point_error = 0.0;  // the same for a refining VAE's encoder alone
  bool encoder_scored = false;
  double nll = 0.0;                  // Σ over windows of the NLL per predicted frame
  long long frames = 0;              // frames scored
};

// The held-out data of evaluate_model: canonical rows and the same rows in model space.
struct EvalData {
  const ModelImpl& model;
  const LossSetup& setup;
  const torch::Tensor& canonical;    // (rows, P*3)
  const torch::Tensor& model_space;  // (rows, model dims)
};

struct FamilyTraining {
  Family family;
  // Its hyper-parameters, read from its own options struct.
  int (*epochs)(const ModelOptions&);
  int (*batch)(const ModelOptions&);
  // The learning rate of the step after `step` of `total` (a constant for most families).
  double (*lr_at)(const ModelOptions&, long long step, long long total);
  TrainingWindows (*windows)(const ModelOptions&);
  // Frames fed through the network per training window (for frames/s).
  long long (*frames_per_window)(const ModelOptions&);
  // Its largest matrix product of one step, MFLOP (train/thread_policy.h).
  double (*step_gemm_mflop)(const ModelOptions&, int dims);

  // Mean loss of one training batch; its randomness a pure function of (seed, step).
  torch::Tensor (*training_loss)(const Network&, const LossSetup&, const torch::Tensor& data,
                                 const torch::Tensor& starts, uint64_t seed, long long step);
  // Mean validation loss over the windows at `starts`, without augmentation.
  torch::Tensor (*validation_loss)(const Network&, const LossSetup&, const torch::Tensor& data,
                                   const torch::Tensor& starts);
  // Adds the held-out windows at `starts` (val_length frames each) to `sums`.
  void (*score)(const EvalData&, const torch::Tensor& starts, EvalSums& sums);
  bool reports_nll = false;  // evaluate_model prints sums.nll per window

  // After backward: steps whose gradient norm jumps far above the run's are scaled down
  // (trainer.cpp, GradientSpikeGuard); weight decay per unit of lr (0 = none).
  bool guards_gradient_spikes = false;
  double (*weight_decay)(const ModelOptions&) = nullptr;
  // Generation feeds it its own frames: the trainer keeps the dancer's placement and fits its
  // σ scale and noise time after training (generate/sigma_fit.h).
  bool feeds_itself = false;
  // Where the training phrases lie in its latent space (models/model_file.h), or null.
  LatentStats (*latent_stats)(const Network&, const ModelOptions&, const torch::Tensor& data,
                              const torch::Tensor& train_starts) = nullptr;
};

const FamilyTraining& family_training(Family family);

// The family's losses (s.options.family), for the trainer, evaluation and tests.
torch::Tensor training_loss(const Network& net, const LossSetup& s, const torch::Tensor& data,
                            const torch::Tensor& starts, uint64_t seed, long long step);
torch::Tensor validation_loss(const Network& net, const LossSetup& s, const torch::Tensor& data,
                              const torch::Tensor& starts);

}  // namespace choreo

// One of the three networks behind a single handle, plus (de)serialisation of weights and
// optimizer state to byte strings for the model file. Internal to choreo_ml (LibTorch).
#pragma once

#include <torch/torch.h>

#include <memory>
#include <string>

#include "models/lstm_mdn.h"
#include "models/options.h"
#include "models/pose_ae.h"
#include "models/seq_vae.h"

namespace choreo {

struct Network {
  Family family = Family::Rnn;
  int64_t dims = 0;  // the model's input space: points*3, or PCA components for a PCA RNN
  // mutable: a forward pass is logically const, but a ModuleHolder hands out const Impl*.
  mutable LstmMdn rnn{nullptr};
  mutable PoseAe pose_ae{nullptr};
  mutable SeqVae seq_vae{nullptr};

  std::shared_ptr<torch::nn::Module> module() const;
};

// Builds with the default torch initialisation; call torch::manual_seed first for determinism.
Network build_network(const ModelOptions& options, int64_t dims);

std::string save_weights(const torch::nn::Module& module);
// Throws choreo::Error naming `what` when the bytes do not match the architecture.
void load_weights(torch::nn::Module& module, const std::string& bytes, const torch::Device& device,
                  const std::string& what);
std::string save_optimizer(const torch::optim::Optimizer& optimizer);
void load_optimizer(torch::optim::Optimizer& optimizer, const std::string& bytes,
                    const std::string& what);

// "" -> CUDA when available, else CPU; "cpu" / "cuda" (throws when CUDA is absent).
torch::Device pick_device(const std::string& name);

// The thread counts of the two pools a CPU step can use: LibTorch's (OpenMP: element-wise work,
// oneDNN) and OpenBLAS's own (fp32 matrix products; libopenblas0-pthread starts one thread per
// core unless told otherwise). Training gives its threads to one of them and one to the other
// (train/thread_policy.h, ComputePool), so that the two never take turns on the same cores.
void set_compute_threads(int torch_threads, int blas_threads);
// The same count for both: where one thread is the rule (generation) or nothing was measured.
inline void set_compute_threads(int threads) { set_compute_threads(threads, threads); }

}  // namespace choreo

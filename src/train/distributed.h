// Data-parallel training on PyTorch's own collective engine (torch.distributed / c10d), so that
// choreo runs under the launchers the field already uses (torchrun, Slurm, Kubernetes) instead of
// a home-made protocol. Rendezvous: c10d::TCPStore hosted by rank 0. Backend: Gloo on CPU (NCCL
// only when the LibTorch build has it and CUDA is present; Debian's 1.13 has neither).
//
//   DistributedOptions o = resolve_distributed_options(flags);   // flags win over WORLD_SIZE, ...
//   ProcessGroup pg(o);                                           // blocks until all ranks join
//   pg.broadcast(model_params, 0);                                // identical start on every rank
//   GradientAverager avg(pg, model_params);
//   for (...) { loss.backward(); avg.average(); optimizer.step(); }
//
// Settings and sharding are in the torch-free distributed_options.h; c10d stays in distributed.cpp.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

#include "train/distributed_options.h"

namespace choreo {

// "gloo" or "nccl": NCCL only when compiled with CHOREO_WITH_NCCL and CUDA is available.
std::string distributed_backend_name();

// One process group (a c10d ProcessGroupGloo). Construction is the rendezvous: it blocks until all
// world_size ranks joined or throws choreo::Error (Io) after options.timeout. Every collective
// likewise throws instead of hanging when a peer died.
class ProcessGroup {
 public:
  explicit ProcessGroup(const DistributedOptions& options);
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  int rank() const { return options_.rank; }
  int world_size() const { return options_.world_size; }
  const DistributedOptions& options() const { return options_; }

  // In place, SUM over ranks. All tensors are reduced in one call (one round trip).
  void allreduce_sum(std::vector<torch::Tensor>& tensors);
  // In place: every rank ends with root's values (used for parameters at start and after resume).
  void broadcast(std::vector<torch::Tensor>& tensors, int root = 0);
  void barrier();

 private:
  void wait_for_all_ranks();
  [[noreturn]] void fail(const std::string& what, const std::exception& e) const;
  DistributedOptions options_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Averages parameter gradients over ranks after backward: gradients are flattened into buckets of
// about bucket_bytes (DDP's 25 MB default), each bucket is all-reduced (SUM) asynchronously, then
// divided by world size and copied back. A parameter without a gradient counts as zeros, so that
// every rank sends the same bucket layout.
class GradientAverager {
 public:
  static constexpr size_t kDefaultBucketBytes = size_t(25) << 20;
  GradientAverager(ProcessGroup& group, std::vector<torch::Tensor> parameters,
                   size_t bucket_bytes = kDefaultBucketBytes);
  void average();
  size_t bucket_count() const { return buckets_.size(); }
  // Payload of one average() per rank (sum of gradient bytes); the ring algorithm moves about
  // 2·(N-1)/N times this over each rank's link.
  size_t bytes_per_step() const { return bytes_per_step_; }

 private:
  ProcessGroup& group_;
  std::vector<torch::Tensor> parameters_;
  std::vector<std::vector<size_t>> buckets_;  // indices into parameters_
  size_t bytes_per_step_ = 0;
};

}  // namespace choreo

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
// Torch-free except for torch::Tensor in the collective signatures; c10d stays in distributed.cpp.
#pragma once

#include <torch/torch.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace choreo {

struct DistributedOptions {
  int world_size = 1;                    // WORLD_SIZE
  int rank = 0;                          // RANK, 0 hosts the TCPStore and alone writes files
  int local_rank = 0;                    // LOCAL_RANK: which GPU of this node
  std::string master_addr = "127.0.0.1"; // MASTER_ADDR
  int master_port = 29500;               // MASTER_PORT (torchrun's default)
  // How long rendezvous and every collective may wait for a missing rank before failing.
  std::chrono::milliseconds timeout{std::chrono::seconds(300)};
  bool enabled() const { return world_size > 1; }
  bool is_main() const { return rank == 0; }
};

// What `choreo train` parsed; a negative number / empty string means "flag not given".
struct DistributedFlags {
  int world_size = -1;
  int rank = -1;
  int local_rank = -1;
  std::string master;       // "HOST:PORT"
  double timeout_s = -1.0;
};

// Reads one environment variable; nullptr when unset. Injected so tests need not touch environ.
using EnvLookup = std::function<const char*(const char*)>;
EnvLookup process_environment();

// Flags win over WORLD_SIZE, RANK, LOCAL_RANK, MASTER_ADDR, MASTER_PORT, CHOREO_DIST_TIMEOUT (s).
// Throws choreo::Error (BadArgument) naming the flag or variable and the expected value.
DistributedOptions resolve_distributed_options(const DistributedFlags& flags,
                                               const EnvLookup& env = process_environment());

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

// This rank's share of an epoch: the same permutation of [0, count) on every rank (a
// portable Fisher-Yates on mt19937_64 seeded from seed and epoch), rank r taking positions
// r, r+N, r+2N, ... The tail beyond a multiple of world_size is dropped so that every rank runs
// the same number of steps (a rank with one batch more would wait forever in all-reduce).
std::vector<size_t> shard_windows(size_t count, uint64_t seed, int epoch, int rank,
                                  int world_size);

}  // namespace choreo

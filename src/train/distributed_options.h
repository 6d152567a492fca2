// Where a data-parallel run's ranks meet and which windows each one trains on. Torch-free, so the
// CLI and TrainRequest can carry the settings; the process group itself is train/distributed.h.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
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

// This rank's share of an epoch: the same permutation of [0, count) on every rank (a
// portable Fisher-Yates on mt19937_64 seeded from seed and epoch), rank r taking positions
// r, r+N, r+2N, ... The tail beyond a multiple of world_size is dropped so that every rank runs
// the same number of steps (a rank with one batch more would wait forever in all-reduce).
std::vector<size_t> shard_windows(size_t count, uint64_t seed, int epoch, int rank,
                                  int world_size);

}  // namespace choreo

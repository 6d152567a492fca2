// How many CPU threads a training run uses, as a rule rather than a number. LibTorch splits a
// GEMM over threads at every timestep; below a few tens of MFLOP the split costs more than it
// gains, and threads that fight other processes for cores (a build, the studio's HTTP
// threads, a second training) make a run up to 40x slower. Torch-free and pure: the rule is a
// function of the model's sizes and the machine's state, so it can be unit-tested.
//
//   ThreadMachine m = current_machine();           // cores, busy cores now
//   ThreadChoice c = choose_threads(options, dims, m, /*serving=*/false);
//   // c.threads, c.reason ("largest GEMM 8.4 MFLOP < 20: one thread")
#pragma once

#include <string>

#include "models/options.h"

namespace choreo {

struct ThreadMachine {
  int cores = 1;        // CPUs this process may run on (affinity)
  int busy_cores = 0;   // cores kept busy by other processes right now (rounded)
  bool bf16_matmul = false;  // the CPU multiplies bfloat16 in hardware (models/lstm_bptt.h)
};

struct ThreadChoice {
  int threads = 1;
  double gemm_mflop = 0.0;  // the largest GEMM of one training step's sequential chain
  std::string reason;       // one line for the log, `choreo info` and the metrics log
};

// The largest matrix product a step has to finish before the next can start, in MFLOP: an
// LSTM's recurrent product 2·B·4H·H per timestep (its input product is batched over time), a
// conv VAE's widest convolution 2·(B·L)·H·5H over the whole batch, a dense layer's 2·B·in·out
// for the pose autoencoder.
double largest_step_gemm_mflop(const ModelOptions& options, int dims);

// Products below this many MFLOP run on one thread. On this project's 2-core development VM two
// threads were slower for every model that was measured, the paper-size VAE (37.7 MFLOP) too:
// 905 frames/s on one thread, 465 on two (docs/benchmarks.md, "Thread policy").
constexpr double kSplitGemmMflop = 200.0;
// The same for an LSTM VAE whose products run in bfloat16: they go to oneDNN on torch's own pool,
// which did gain from a second core (paper-size VAE, 6 steps: 1,411 frames/s on one thread,
// 1,851 on two), where fp32's OpenBLAS pool beside torch's did not.
constexpr double kSplitBf16GemmMflop = 20.0;

// One thread below kSplitGemmMflop (kSplitBf16GemmMflop for bf16 LSTMs); otherwise every core
// that is not busy, less one while the studio serves requests (`serving`), never fewer than one.
ThreadChoice choose_threads(const ModelOptions& options, int dims, const ThreadMachine& machine,
                            bool serving);

// This process's cores (sched_getaffinity) and how many cores the machine is using now,
// measured from /proc/stat over 200 ms (the load average lags by a minute).
ThreadMachine current_machine();

}  // namespace choreo

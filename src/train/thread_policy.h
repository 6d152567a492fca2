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

// The two thread pools a CPU step can use. LibTorch runs its element-wise work, oneDNN's
// convolutions and its bfloat16 products on its own (OpenMP) pool; fp32 matrix products go to
// OpenBLAS, whose pthreads pool is separate. Given the same cores, the two take turns on them:
// the paper-size fp32 VAE trained at 540 frames/s with both pools at 2 threads, 1,068 on one
// thread, and 1,347 with OpenBLAS at 2 and torch at 1 (docs/benchmarks.md, "Thread policy").
// So the threads go to the pool that does the model's products, and the other keeps one.
enum class ComputePool { Torch, Blas };
const char* to_string(ComputePool pool);  // "torch", "OpenBLAS"

struct ThreadChoice {
  int threads = 1;
  ComputePool pool = ComputePool::Blas;  // the pool that gets `threads`; the other runs on one
  double gemm_mflop = 0.0;  // the largest GEMM of one training step's sequential chain
  std::string reason;       // one line for the log, `choreo info` and the metrics log

  // What to hand models/network.h's set_compute_threads(torch, blas).
  int torch_threads() const { return pool == ComputePool::Torch ? threads : 1; }
  int blas_threads() const { return pool == ComputePool::Blas ? threads : 1; }
};

// The largest matrix product a step has to finish before the next can start, in MFLOP, as each
// family estimates it (train/families/): an LSTM's recurrent product 2·B·4H·H per timestep (its
// input product is batched over time), a conv VAE's widest convolution 2·(B·L)·H·5H over the
// whole batch, a dense layer's 2·B·in·out for the pose autoencoder.
double largest_step_gemm_mflop(const ModelOptions& options, int dims);

// Where a model's products run: a conv VAE's convolutions and a bf16 LSTM VAE's products (on a
// CPU that multiplies bfloat16 in hardware, `bf16_matmul`) in torch's pool, every other fp32
// product in OpenBLAS's.
ComputePool compute_pool(const ModelOptions& options, bool bf16_matmul);

// Products below these many MFLOP run on one thread (2-core development VM, each pool alone):
// - fp32 products in OpenBLAS's pool, 6, between the largest product that lost and the smallest
//   that gained: on two threads the quick pose AE (4.2 MFLOP) lost 21 and 31 % in two runs, the
//   paper one (1.1) 3-41 % in three; the quick RNN (8.4) gained 6-9 % in three, the paper-size
//   VAE (37.7) went from 1,068 to 1,347 frames/s, the paper RNN (134) from 1,014 to 1,521.
constexpr double kSplitBlasGemmMflop = 6.0;
// - a conv VAE's convolutions in torch's pool (oneDNN), 200: at 671 MFLOP (the quick VAE) two
//   threads made 23,099 frames/s against 15,259; at 168 MFLOP (its 128-channel predecessor) they
//   made 37,655 against 45,263, though with both pools at 2 then.
constexpr double kSplitGemmMflop = 200.0;
// - an LSTM VAE's bfloat16 products in torch's pool (oneDNN), 20: the paper-size VAE, 6 steps,
//   1,411 frames/s on one thread, 1,851 on two.
constexpr double kSplitBf16GemmMflop = 20.0;

// One thread below the pool's threshold above; otherwise every core that is not busy, less one
// while the studio serves requests (`serving`), never fewer than one.
ThreadChoice choose_threads(const ModelOptions& options, int dims, const ThreadMachine& machine,
                            bool serving);

// This process's cores (sched_getaffinity) and how many cores the machine is using now,
// measured from /proc/stat over 200 ms (the load average lags by a minute).
ThreadMachine current_machine();

}  // namespace choreo

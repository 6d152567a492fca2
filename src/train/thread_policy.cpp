#include "train/thread_policy.h"

#include <fmt/format.h>
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <string>
#include <thread>

#include "models/lstm_bptt.h"  // cpu_has_bf16_matmul
#include "train/families/family_training.h"

namespace choreo {

double largest_step_gemm_mflop(const ModelOptions& o, int dims) {
  return family_training(o.family).step_gemm_mflop(o, dims);
}

const char* to_string(ComputePool pool) { return pool == ComputePool::Torch ? "torch" : "OpenBLAS"; }

namespace {

bool bf16_lstm_vae(const ModelOptions& o, bool bf16_matmul) {
  return bf16_matmul && o.family == Family::SeqVae && o.seq_vae.arch == "lstm" && o.seq_vae.bf16;
}

}  // namespace

ComputePool compute_pool(const ModelOptions& o, bool bf16_matmul) {
  const bool conv = o.family == Family::SeqVae && o.seq_vae.arch != "lstm";
  return conv || bf16_lstm_vae(o, bf16_matmul) ? ComputePool::Torch : ComputePool::Blas;
}

ThreadChoice choose_threads(const ModelOptions& options, int dims, const ThreadMachine& machine,
                            bool serving) {
  ThreadChoice c;
  c.gemm_mflop = largest_step_gemm_mflop(options, dims);
  c.pool = compute_pool(options, machine.bf16_matmul);
  const bool bf16 = bf16_lstm_vae(options, machine.bf16_matmul);
  const double split = bf16                           ? kSplitBf16GemmMflop
                       : c.pool == ComputePool::Torch ? kSplitGemmMflop
                                                      : kSplitBlasGemmMflop;
  if (c.gemm_mflop < split) {
    c.threads = 1;
    c.reason = fmt::format("largest GEMM {:.1f} MFLOP < {:.0f}{}: one thread", c.gemm_mflop, split,
                           bf16 ? " (bf16)" : "");
    return c;
  }
  const int cores = std::max(1, machine.cores);
  const int idle = std::max(1, cores - std::max(0, machine.busy_cores));
  c.threads = std::max(1, idle - (serving ? 1 : 0));
  c.reason = fmt::format("largest GEMM {:.1f} MFLOP{}: {} of {} cores ({} busy{}) in {}'s pool",
                         c.gemm_mflop, bf16 ? " (bf16)" : "", c.threads, cores,
                         std::max(0, machine.busy_cores), serving ? ", one kept for the studio" : "",
                         to_string(c.pool));
  return c;
}

namespace {

// Busy and total jiffies of all CPUs from /proc/stat's first line; false when unreadable.
bool cpu_jiffies(long long* busy, long long* total) {
  std::ifstream stat("/proc/stat");
  std::string cpu;
  long long v[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  if (!(stat >> cpu) || cpu != "cpu") return false;
  for (long long& x : v) stat >> x;  // user nice system idle iowait irq softirq steal
  *total = 0;
  for (long long x : v) *total += x;
  *busy = *total - v[3] - v[4];
  return *total > 0;
}

}  // namespace

ThreadMachine current_machine() {
  ThreadMachine m;
  m.bf16_matmul = cpu_has_bf16_matmul();
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0)
    m.cores = std::max(1, CPU_COUNT(&set));
  else
    m.cores = std::max(1, int(std::thread::hardware_concurrency()));
  // What the other processes use right now, over a fifth of a second: the load average lags by
  // a minute and would count a training that just ended as still running.
  long long b0 = 0, t0 = 0, b1 = 0, t1 = 0;
  const int machine_cores = std::max(1, int(std::thread::hardware_concurrency()));
  if (cpu_jiffies(&b0, &t0)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (cpu_jiffies(&b1, &t1) && t1 > t0) {
      const double busy = double(b1 - b0) / double(t1 - t0) * machine_cores;
      m.busy_cores = std::clamp(int(std::lround(busy)), 0, m.cores);
    }
  }
  return m;
}

}  // namespace choreo

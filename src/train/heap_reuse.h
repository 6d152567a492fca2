// Keeps the memory a training step frees for the next step instead of handing it back to the
// operating system, while a training run lasts.
//
// Why: glibc's malloc serves every block above its mmap threshold (128 KB, rising to at most
// 32 MB) with a fresh mmap and unmaps it on free, and trims the heap's free top above 128 KB.
// A training step allocates and frees the same tensors every step (the paper VAE's LSTM traces
// are 25 MB per layer), so each step faulted them in again, page by page: 1.1 million page
// faults in 14 paper-VAE steps; without them the same steps took 14.7 s instead of 24.0
// (docs/benchmarks.md, "Page faults").
// With every block taken from the heap and the heap never trimmed, the same blocks come back.
// The cost is that the process keeps its peak footprint until the run ends; the guard then
// sets the thresholds where glibc's own rule would have taken them and returns the free memory
// (malloc_trim), which matters in the studio, where training is one job of a long-running
// server.
//
//   { HeapReuse keep; ... train ... }   // nested or concurrent guards: the last one restores
#pragma once

namespace choreo {

class HeapReuse {
 public:
  HeapReuse();
  ~HeapReuse();
  HeapReuse(const HeapReuse&) = delete;
  HeapReuse& operator=(const HeapReuse&) = delete;
};

}  // namespace choreo

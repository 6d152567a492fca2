// The CPU threads LibTorch and OpenBLAS use for generation, settable without LibTorch headers.
// Live generation is batch 1 (GEMVs far below the thread policy's 200 MFLOP split, see
// train/thread_policy.h): one thread streams the paper-size RNN on 27% of a core where the
// default two take 63% and jitter more (docs/benchmarks.md, "Live"). Process-wide: the caller
// (`choreo live`, not a studio that also trains) decides.
#pragma once

namespace choreo {

void set_generation_threads(int threads);

}  // namespace choreo

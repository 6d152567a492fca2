#include "train/heap_reuse.h"

#include <mutex>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace choreo {

namespace {
std::mutex g_mutex;
int g_holders = 0;  // guards alive; the settings change only at 0 <-> 1

#if defined(__GLIBC__)
constexpr int kKeepAll = 1 << 30;  // 1 GiB: above any one block a training step frees
// After a run: where glibc's own rising threshold ends (32 MB, the heap trimmed above twice
// that). Any mallopt call switches that rule off for good, and its starting point, 128 KB,
// would send every later block above it to mmap again.
constexpr int kMmapAfter = 32 << 20;
constexpr int kTrimAfter = 64 << 20;
#endif
}  // namespace

HeapReuse::HeapReuse() {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_holders++ > 0) return;
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, kKeepAll);
  mallopt(M_TRIM_THRESHOLD, kKeepAll);
#endif
}

HeapReuse::~HeapReuse() {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (--g_holders > 0) return;
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, kMmapAfter);
  mallopt(M_TRIM_THRESHOLD, kTrimAfter);
  malloc_trim(0);  // the free memory back to the system
#endif
}

}  // namespace choreo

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
constexpr int kGlibcDefault = 128 * 1024;  // M_MMAP_THRESHOLD and M_TRIM_THRESHOLD's defaults
constexpr int kKeepAll = 1 << 30;          // 1 GiB: above any one block a training step frees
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
  // The defaults' values; glibc's own rising threshold stays off, as after any mallopt call.
  mallopt(M_MMAP_THRESHOLD, kGlibcDefault);
  mallopt(M_TRIM_THRESHOLD, kGlibcDefault);
  malloc_trim(0);
#endif
}

}  // namespace choreo

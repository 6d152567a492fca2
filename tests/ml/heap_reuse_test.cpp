// train/heap_reuse.h: while a guard lives, a large freed block stays in the heap (no mmap per
// allocation, so a training step's tensors come back without page faults); after the last
// guard, the freed memory goes back to the system.
#include "train/heap_reuse.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace choreo {
namespace {

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kOwnMalloc = false;  // the sanitizer's allocator replaces glibc's
#elif defined(__GLIBC__)
constexpr bool kOwnMalloc = true;
#else
constexpr bool kOwnMalloc = false;
#endif

#if defined(__GLIBC__)
// Bytes glibc holds in mmapped blocks while a 64 MiB block (above glibc's largest automatic
// threshold, 32 MiB) is allocated and written, minus those held before.
size_t mmapped_by_a_large_block() {
  const size_t before = mallinfo2().hblkhd;
  const size_t n = size_t(64) << 20;
  char* p = static_cast<char*>(std::malloc(n));
  std::memset(p, 1, n);
  asm volatile("" : : "r"(p) : "memory");  // the compiler may not drop the block as unused
  const size_t during = mallinfo2().hblkhd;
  std::free(p);
  return during - before;
}

// The process's resident bytes (/proc/self/statm, second field, in pages).
long long resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  long long size = 0, resident = 0;
  statm >> size >> resident;
  return resident * sysconf(_SC_PAGESIZE);
}
#endif

TEST(HeapReuse, KeepsLargeFreedBlocksWhileAGuardLivesAndReturnsThemAfter) {
  if (!kOwnMalloc) GTEST_SKIP() << "needs glibc's own malloc (not a sanitizer's)";
#if defined(__GLIBC__)
  ASSERT_GT(mmapped_by_a_large_block(), 0u) << "glibc's default: a 64 MiB block is mmapped";
  long long kept = 0;
  {
    HeapReuse outer;
    {
      HeapReuse inner;
      EXPECT_EQ(mmapped_by_a_large_block(), 0u);
    }
    EXPECT_EQ(mmapped_by_a_large_block(), 0u) << "the outer guard still holds";
    kept = resident_bytes();  // the freed 64 MiB are still resident, ready for the next step
  }
  EXPECT_LT(resident_bytes(), kept - (32ll << 20)) << "the last guard gives the freed memory back";
#endif
}

}  // namespace
}  // namespace choreo

#include "clothsense/core/allocator.hpp"

// <cstdlib> first: it defines __GLIBC__ (through <features.h>), which the test below needs; without a C library
// header before it the test is always false and the function does nothing.
#include <cstdlib>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace clothsense::core {

void keep_large_blocks_in_heap() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);  // glibc's largest allowed value on 64-bit systems
  mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
#endif
}

}  // namespace clothsense::core

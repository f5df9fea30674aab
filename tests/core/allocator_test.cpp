#include "clothsense/core/allocator.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace clothsense::core {
namespace {

#if defined(__GLIBC__)
// glibc's defaults serve a block above 128 KB with mmap (mallinfo2().hblkhd grows) and give a freed heap top above
// 128 KB back to the system (mallinfo2().arena shrinks). After keep_large_blocks_in_heap an 8 MB block (a few
// 640x480 float images) comes from the heap and its memory stays there once freed.
TEST(KeepLargeBlocksInHeap, An8MbBlockComesFromTheHeapAndStaysAfterFree) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer serves malloc from its own allocator: glibc's heap statistics do not see it";
#endif
  keep_large_blocks_in_heap();
  constexpr std::size_t kBlockBytes = std::size_t{8} << 20;
  const std::size_t mapped_before = mallinfo2().hblkhd;
  void* block = std::malloc(kBlockBytes);
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, kBlockBytes);
  EXPECT_EQ(mallinfo2().hblkhd, mapped_before) << "the block was mmap'd";
  const std::size_t heap_with_block = mallinfo2().arena;
  EXPECT_GE(heap_with_block, kBlockBytes);
  std::free(block);
  EXPECT_EQ(mallinfo2().arena, heap_with_block) << "the heap was trimmed after the free";
}
#endif

}  // namespace
}  // namespace clothsense::core

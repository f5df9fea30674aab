// Linked into every benchmark: the process set-up of the `clothsense` tool (core/allocator.hpp), so that a
// benchmark measures the library as the tool runs it.
#include "clothsense/core/allocator.hpp"

namespace {
[[maybe_unused]] const bool kSetUp = (clothsense::core::keep_large_blocks_in_heap(), true);
}  // namespace

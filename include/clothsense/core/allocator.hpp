#pragma once
/// \file allocator.hpp
/// A process-wide setting for programs built on clothsense (the `clothsense` tool and the benchmarks call it first).
///
/// The library allocates and frees images of 1–40 MB many times a second (640×480 float images, a graph cut's edge
/// arrays, SIFT's scale space). glibc serves such blocks with fresh mmap'd pages until its adaptive threshold has
/// grown past them, and returns freed heap tops to the system; every reuse then page-faults the memory in again
/// (about 15 % of the time of the lying features was page faults). Nothing in the results depends on it.

namespace clothsense::core {

/// Keeps blocks up to 32 MB in the heap and freed memory up to 256 MB in the process (glibc's M_MMAP_THRESHOLD and
/// M_TRIM_THRESHOLD); a no-op with other C libraries. Call once, before any threads start. Process-wide, so the
/// library never calls it itself: a program chooses it.
void keep_large_blocks_in_heap();

}  // namespace clothsense::core

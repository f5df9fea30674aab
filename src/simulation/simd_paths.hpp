#pragma once
/// \file simd_paths.hpp
/// Which vector paths the renderer, the rasteriser and the Kinect model take (private to the simulation module and
/// its tests). Each hot loop has an SSE2 path, the x86-64 baseline, and an AVX2 path for CPUs that have AVX2 (compiled
/// for AVX2 alone, without FMA): per value the same IEEE operations in the same order, so both write the same bytes.

namespace clothsense::simulation::detail {

/// True where the CPU has AVX2 and set_avx2_allowed has not turned the AVX2 paths off.
bool use_avx2();

/// For tests that compare the two paths: false makes every later call take the SSE2 paths, true (the default) lets
/// CPUs with AVX2 take the AVX2 ones. Not for use while a render runs on another thread.
void set_avx2_allowed(bool allowed);

}  // namespace clothsense::simulation::detail

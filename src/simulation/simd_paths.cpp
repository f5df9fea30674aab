// Which vector paths the simulation's hot loops take (see simd_paths.hpp).

#include "simd_paths.hpp"

#include <atomic>

namespace clothsense::simulation::detail {

namespace {

std::atomic<bool> g_avx2_allowed{true};

}  // namespace

bool use_avx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has && g_avx2_allowed.load(std::memory_order_relaxed);
}

void set_avx2_allowed(bool allowed) { g_avx2_allowed.store(allowed, std::memory_order_relaxed); }

}  // namespace clothsense::simulation::detail

#pragma once
/// \file progress.hpp
/// Progress reporting: the library never prints; long work calls a callback the app turns into a bar.

#include <cstddef>
#include <functional>
#include <string>

namespace clothsense::core {

struct Progress {
  std::string stage;      ///< what is being done ("simulating pile 3")
  std::size_t done = 0;   ///< units finished
  std::size_t total = 0;  ///< units in all (0 = unknown)
};

/// Called from the working thread; must be cheap. An empty function means "no progress wanted".
using ProgressFn = std::function<void(const Progress&)>;

inline void report(const ProgressFn& fn, const std::string& stage, std::size_t done, std::size_t total) {
  if (fn) fn(Progress{stage, done, total});
}

}  // namespace clothsense::core

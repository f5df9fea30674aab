#pragma once
// Shared by the fuzz targets: the reader contract (docs/reliability.md) and a scratch file per process.
//
// Contract: on any input a reader returns or throws clothsense::Error. Every other exception escapes the target
// (libFuzzer reports it as a crash), as do sanitizer reports, timeouts and running out of the memory limit.

#include <unistd.h>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "clothsense/core/error.hpp"

namespace clothsense::fuzz {

/// A folder of this process's own under the system temp folder, created on first use and reused.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("clothsense-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Writes `size` bytes to `path` (replacing it).
inline void write_bytes(const std::filesystem::path& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

/// The input as the file `name` in the scratch folder; returns its path.
inline std::string input_file(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const std::filesystem::path p = scratch_dir() / name;
  write_bytes(p, data, size);
  return p.string();
}

/// Runs `read`; clothsense::Error is the documented outcome for bad input, anything else escapes.
template <class F>
void expect_value_or_error(F&& read) {
  try {
    read();
  } catch (const clothsense::Error&) {
  }
}

}  // namespace clothsense::fuzz

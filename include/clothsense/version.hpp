#pragma once
/// \file version.hpp

namespace clothsense {
/// Library version (semantic versioning).
inline constexpr const char* kVersion = "0.1.0";
/// Version of the on-disk formats in docs/formats.md; written into every file that carries one.
inline constexpr int kFormatVersion = 1;
}  // namespace clothsense

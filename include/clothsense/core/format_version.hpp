#pragma once
/// \file format_version.hpp
/// The check every versioned reader makes (docs/formats.md): a file of a newer or unknown format version is refused,
/// not read as if it were the current one.

#include <nlohmann/json.hpp>
#include <string>

namespace clothsense::core {

/// Throws clothsense::Error naming `path` when `j` has field `key` and it is not the integer `supported`
/// ("<what> format_version 99 is not supported (this build reads 1)"). A file without the field is accepted (files
/// written by hand or by other tools, such as Open3D's camera JSON).
void check_format_version(const nlohmann::json& j, const char* key, int supported, const std::string& path,
                          const std::string& what);

}  // namespace clothsense::core

#pragma once
/// \file atomic_file.hpp
/// Writers write to a temporary name beside the target and rename when complete, so an interrupted
/// run never leaves a half-written file under the real name (DESIGN.md, "On-disk formats").

#include <functional>
#include <opencv2/core.hpp>
#include <string>

namespace clothsense::core {

/// Calls `write(tmp_path)`, which must create the file at `tmp_path`; then renames it to `path`.
/// The temporary name keeps the extension (".name.tmp-PID.ext"), so writers that pick a format by
/// extension work. If `write` throws or creates nothing, the temporary file is removed and
/// clothsense::Error is thrown; `path` is untouched.
void write_atomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);

/// Text file, written atomically.
void write_text_file(const std::string& path, const std::string& text);

/// Image (format by extension, e.g. .png), written atomically. Throws on an empty image or a
/// failed encode.
void write_image(const std::string& path, const cv::Mat& image);

/// Whole file as a string; throws clothsense::Error if it cannot be read.
std::string read_text_file(const std::string& path);

/// Creates the directory (and parents) if needed; throws if that fails or the path is a file.
void ensure_directory(const std::string& path);

}  // namespace clothsense::core

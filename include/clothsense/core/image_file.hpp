#pragma once
/// \file image_file.hpp
/// The one place images are read from files: the size is checked from the file's header before anything is decoded,
/// and PNG (every image file clothsense writes) is decoded by libpng with its messages turned into one
/// clothsense::Error instead of lines on stderr.

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>  // the cv::IMREAD_* flags read_image_file takes
#include <string>

namespace clothsense::core {

/// Largest image side any reader decodes [px] (docs/formats.md, "Limits").
constexpr int kMaxImageSidePx = 16384;
/// Largest image area any reader decodes [px]: 64 Mi pixels (a 16-bit 8k x 8k image, 128 MB decoded).
constexpr std::int64_t kMaxImagePixels = std::int64_t{64} << 20;

/// Smallest side of a sensor image the readers of frames, height images and hanging views accept [px]: every depth
/// camera gives more, and the skills' windows and graphs need it (a 1x1 frame failed deep inside OpenCV).
constexpr int kMinSensorImageSidePx = 32;
/// Throws clothsense::Error naming `path` when `image` is smaller than kMinSensorImageSidePx on a side.
void check_sensor_image_size(const cv::Mat& image, const std::string& path);

/// Reads an image file as cv::imread(path, flags) does for flags cv::IMREAD_UNCHANGED, cv::IMREAD_COLOR,
/// cv::IMREAD_GRAYSCALE or cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR (BGR channel order), with the checks above.
/// Throws clothsense::Error naming `path`: no such file, a folder, larger than the limits, truncated or corrupt (the
/// decoder's reason), not an image.
cv::Mat read_image_file(const std::string& path, int flags);

/// The width and height in a PNG's or JPEG's header [px]; (-1, -1) for other formats. Throws clothsense::Error when
/// the file cannot be opened.
cv::Size image_file_size(const std::string& path);

}  // namespace clothsense::core

#pragma once
// Private: an 8-bit grey image of a colour (CV_8UC3, BGR) or grey (CV_8UC1) frame, for the optical-flow stages.

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "clothsense/core/error.hpp"

namespace clothsense::tracking::detail {

/// `image` itself when it is CV_8UC1, else its BGR → grey conversion. Throws clothsense::Error naming `where` and
/// `what` ("previous image") when it is empty or of another type.
inline cv::Mat grey_of(const cv::Mat& image, const char* where, const char* what) {
  if (image.empty()) throw Error(where, std::string(what) + " is empty");
  if (image.type() == CV_8UC1) return image;
  if (image.type() != CV_8UC3) throw Error(where, std::string(what) + " must be CV_8UC3 or CV_8UC1");
  cv::Mat g;
  cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
  return g;
}

}  // namespace clothsense::tracking::detail

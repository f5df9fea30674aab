#pragma once
/// \file image_pool.hpp
/// Images that earlier calls handed out and their callers have released, for reuse (private to the sensor models).

#include <mutex>
#include <opencv2/core.hpp>
#include <vector>

namespace clothsense::simulation::detail {

/// Output images of earlier calls that their callers have released, for reuse: a 640×480 render writes 11 MB, and
/// fresh pages from the system cost more than the ray cast (the allocator returns freed blocks this large to the
/// system). An image is reused only when the pool holds its one reference; the pool keeps at most `max_images`.
class ImagePool {
 public:
  explicit ImagePool(std::size_t max_images = 32) : max_images_(max_images) {}  ///< 32: the 8 images of 4 renders

  cv::Mat take(int rows, int cols, int type) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (cv::Mat& m : images_)
      if (m.rows == rows && m.cols == cols && m.type() == type && CV_XADD(&m.u->refcount, 0) == 1) return m;
    cv::Mat fresh(rows, cols, type);
    if (images_.size() < max_images_) images_.push_back(fresh);
    return fresh;
  }

 private:
  std::size_t max_images_;
  std::mutex mutex_;
  std::vector<cv::Mat> images_;
};

}  // namespace clothsense::simulation::detail

#pragma once
/// \file frame_source.hpp
/// The seam for sensors: a simulated camera, a recorded sequence, later a live driver.

#include <optional>

#include "clothsense/core/rgbd_frame.hpp"

namespace clothsense::core {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The next frame, or nullopt at the end of the stream.
  virtual std::optional<RgbdFrame> next() = 0;
};

}  // namespace clothsense::core

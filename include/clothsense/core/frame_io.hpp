#pragma once
/// \file frame_io.hpp
/// Reading and writing RGB-D frames and camera intrinsics (docs/formats.md, "Frames", version 1).
///
/// Layouts read:
/// - ours: `NNNNNN.color.png` + `NNNNNN.depth.png` (16-bit, units of depth_scale) beside `camera.json`;
/// - TUM RGB-D: `rgb/`, `depth/` and an association file (`associations.txt`, `assoc.txt`, or
///   `rgb.txt` + `depth.txt` matched by nearest timestamp), depth scale 5000;
/// - an association/match file of two columns of image paths (`depth/0.png color/0.jpg`, either order);
/// - a single colour + depth pair given by path.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/camera.hpp"
#include "clothsense/core/frame_source.hpp"
#include "clothsense/core/rgbd_frame.hpp"

namespace clothsense::core {

/// Intrinsics plus the depth scale of the 16-bit depth files beside them.
struct CameraInfo {
  Camera camera;
  double depth_scale = 1000.0;  ///< depth units per metre
};

/// Reads `camera.json`: {"fx","fy","cx","cy","width","height"} and optional "depth_scale"
/// (default 1000). Also accepts Open3D's {"width","height","intrinsic_matrix":[9, column-major]}.
/// Throws clothsense::Error naming the file and the field when a field is missing or invalid.
CameraInfo read_camera_json(const std::string& path);
void write_camera_json(const std::string& path, const CameraInfo& info);

/// 16-bit depth PNG → metres. Throws if the file is missing or unreadable, not 16-bit single-channel, or smaller
/// than kMinSensorImageSidePx on a side (image_file.hpp).
cv::Mat read_depth_png(const std::string& path, double depth_scale = 1000.0);
/// Metres → 16-bit depth PNG (atomically). Depth beyond 65535 units is written as 0 (no reading).
void write_depth_png(const std::string& path, const cv::Mat& depth_m, double depth_scale = 1000.0);
/// 8-bit colour image (PNG/JPEG) as BGR; grey images are expanded to 3 channels. Throws as read_depth_png.
cv::Mat read_color_image(const std::string& path);

/// One frame from a colour and a depth file. Throws if sizes differ from each other or from the camera.
RgbdFrame read_frame_pair(const std::string& color_path, const std::string& depth_path, const Camera& camera,
                          double depth_scale = 1000.0, double t_s = 0.0);

/// The frames of a folder in any of the layouts above, in order.
class FrameSequence {
 public:
  enum class Layout { kClothsense, kTum, kMatchFile };

  /// Opens a folder; `camera_override` replaces the intrinsics found there (TUM and match-file
  /// folders without a camera.json default to Camera::kinect()). Throws if no layout is recognised.
  explicit FrameSequence(const std::string& dir, std::optional<CameraInfo> camera_override = std::nullopt);

  std::size_t size() const { return entries_.size(); }
  Layout layout() const { return layout_; }
  const CameraInfo& camera_info() const { return info_; }
  /// Frame i (0-based); throws if i is out of range or its files are bad.
  RgbdFrame read(std::size_t i) const;
  /// The frame's number as written in its file name (ours) or its position (others).
  int frame_number(std::size_t i) const { return entries_.at(i).number; }

 private:
  struct Entry {
    std::string color, depth;
    double t_s = 0;
    int number = 0;
  };
  Layout layout_ = Layout::kClothsense;
  CameraInfo info_;
  std::vector<Entry> entries_;
};

/// A FrameSource over a FrameSequence.
class SequenceFrameSource : public FrameSource {
 public:
  explicit SequenceFrameSource(FrameSequence sequence) : sequence_(std::move(sequence)) {}
  std::optional<RgbdFrame> next() override;

 private:
  FrameSequence sequence_;
  std::size_t next_ = 0;
};

/// `NNNNNN` with six digits.
std::string frame_stem(int number);

/// Writes frame `number` in our layout into `dir` (`NNNNNN.color.png`, `NNNNNN.depth.png`); writes
/// `camera.json` too if it is not there yet. Every file is written atomically.
void write_frame(const std::string& dir, int number, const RgbdFrame& frame, double depth_scale = 1000.0);

}  // namespace clothsense::core

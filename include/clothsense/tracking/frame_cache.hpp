#pragma once
/// \file frame_cache.hpp
/// Work the tracker does on a frame that depends on the frame alone (and on options), not on the tracker's state,
/// done once when several trackers run on the same video (the pose experiment tracks each sequence 14-19 times with
/// different options): the skin detector's mask of a frame, the support plane of a frame and the pixels on or
/// under it, and the first frame's garment mask (segment_first_frame). A tracker given a cache
/// (TrackerStartOptions::cache, MeshTracker::use_frame_cache) takes these from it; its results are the same bytes
/// as without one.
///
/// A frame is known by its pixel buffers (the colour's and the depth's data pointers); the cache keeps a reference
/// to them, so the frames must not be changed in place while the cache lives. A skin detector is known by its
/// address and is served only once held (hold()), which keeps it alive. Not thread-safe: one cache per thread
/// (e.g. one per sequence).
///
/// Usage: `auto cache = std::make_shared<FrameCache>();`
///        `for (options : runs) { start.cache = cache; auto s = MeshTracker::start(video[0], options, skin, start); ... }`

#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "clothsense/core/rgbd_frame.hpp"
#include "clothsense/segmentation/skin_detector.hpp"
#include "clothsense/tracking/feature_correspondence.hpp"
#include "clothsense/tracking/support_plane.hpp"

namespace clothsense::tracking {

struct GarmentSegmentationOptions;

class FrameCache {
 public:
  FrameCache();
  ~FrameCache();
  FrameCache(const FrameCache&) = delete;
  FrameCache& operator=(const FrameCache&) = delete;

  /// Keeps `skin` alive for the cache's lifetime, so that its masks may be served by its address.
  void hold(std::shared_ptr<const segmentation::SkinDetector> skin);
  /// skin.detect(frame.color), computed once per frame and held detector (computed each time for one not held).
  /// The returned image shares the cache's buffer: read it, do not change it.
  cv::Mat skin_mask(const core::RgbdFrame& frame, const segmentation::SkinDetector& skin);
  /// find_support_plane(frame, options), computed once per frame and options.
  std::optional<SupportPlane> support_plane(const core::RgbdFrame& frame, const SupportPlaneOptions& options);
  /// support_plane_mask(frame, plane, margin_m) of the frame's support plane (every pixel on or under it; empty when
  /// no plane is found), computed once per frame, options and margin. Shares the cache's buffer: read it only.
  cv::Mat support_mask(const core::RgbdFrame& frame, const SupportPlaneOptions& options, double margin_m);

  /// The first frame's garment mask stored by store_first_frame_mask for this frame, skin detector (null = none)
  /// and segmentation options; nullopt when none is stored. Shares the cache's buffer: read it only.
  std::optional<cv::Mat> first_frame_mask(const core::RgbdFrame& frame, const segmentation::SkinDetector* skin,
                                          const GarmentSegmentationOptions& options);
  /// Stores segment_first_frame(frame, skin, options) (only for a held skin detector or none).
  void store_first_frame_mask(const core::RgbdFrame& frame, const segmentation::SkinDetector* skin,
                              const GarmentSegmentationOptions& options, const cv::Mat& mask);

  /// make_feature_detector(kind, max_features)->detect(frame.color, mask), computed once per frame, detector and
  /// mask (two runs whose masks agree pixel for pixel get the same features; the masks are compared exactly).
  /// `detector` must be that detector. Returns a copy.
  Features features(const core::RgbdFrame& frame, const cv::Mat& mask, FeatureKind kind, int max_features,
                    const FeatureDetector& detector);

  /// The number of results served from the cache so far (for tests).
  long hits() const { return hits_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long hits_ = 0;
};

/// True when every field of the two option sets is equal (what decides whether a cached result may be served).
bool same_options(const SupportPlaneOptions& a, const SupportPlaneOptions& b);
bool same_options(const GarmentSegmentationOptions& a, const GarmentSegmentationOptions& b);

}  // namespace clothsense::tracking

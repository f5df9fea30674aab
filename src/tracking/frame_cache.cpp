#include "clothsense/tracking/frame_cache.hpp"

#include <algorithm>
#include <cstring>

#include "clothsense/tracking/garment_segmentation.hpp"

namespace clothsense::tracking {

// Every field: a field added to these option structs must be added here, or the cache may serve a result computed
// with other options.
bool same_options(const SupportPlaneOptions& a, const SupportPlaneOptions& b) {
  return a.max_tilt_deg == b.max_tilt_deg && a.inlier_m == b.inlier_m && a.iterations == b.iterations &&
         a.stride_px == b.stride_px && a.min_inlier_fraction == b.min_inlier_fraction &&
         a.max_depth_m == b.max_depth_m && a.seed == b.seed;
}

namespace {
bool same_graph_cut(const segmentation::DepthGraphCutOptions& a, const segmentation::DepthGraphCutOptions& b) {
  return a.sigma_t_m == b.sigma_t_m && a.sigma_n_m == b.sigma_n_m && a.sigma_c == b.sigma_c &&
         a.n_link_weight == b.n_link_weight && a.neighbourhood == b.neighbourhood && a.mu_d_m == b.mu_d_m &&
         a.d_inf_m == b.d_inf_m && a.downsample == b.downsample;
}
}  // namespace

bool same_options(const GarmentSegmentationOptions& a, const GarmentSegmentationOptions& b) {
  return same_graph_cut(a.graph_cut, b.graph_cut) && a.adaptive_sigma_t == b.adaptive_sigma_t &&
         a.sigma_t_factor == b.sigma_t_factor && a.mu_from_mesh == b.mu_from_mesh &&
         a.mu_from_depth_under_mesh == b.mu_from_depth_under_mesh && a.mu_window_m == b.mu_window_m &&
         a.first_frame_mu_d_m == b.first_frame_mu_d_m && a.first_frame_refinements == b.first_frame_refinements &&
         a.first_frame_margin_m == b.first_frame_margin_m && a.largest_component == b.largest_component &&
         a.roi_margin_px == b.roi_margin_px && a.exclude_support == b.exclude_support &&
         same_options(a.support_plane, b.support_plane) && a.support_margin_m == b.support_margin_m;
}

struct FrameCache::Impl {
  // One frame's cached results; `color` and `depth` hold its buffers (so their addresses are not reused).
  struct SupportEntry {
    SupportPlaneOptions options;
    std::optional<SupportPlane> plane;
    std::vector<std::pair<double, cv::Mat>> masks;  // margin -> support_plane_mask
  };
  struct FirstMask {
    const segmentation::SkinDetector* skin;
    GarmentSegmentationOptions options;
    cv::Mat mask;
  };
  struct FeatureEntry {
    FeatureKind kind;
    int max_features;
    cv::Mat mask;  // continuous CV_8U
    Features features;
  };
  struct Entry {
    cv::Mat color, depth;
    std::vector<FeatureEntry> features;
    std::vector<std::pair<const segmentation::SkinDetector*, cv::Mat>> skin;
    std::vector<SupportEntry> support;
    std::vector<FirstMask> first;
  };
  std::vector<Entry> frames;
  std::vector<std::shared_ptr<const segmentation::SkinDetector>> held;

  static bool is(const Entry& e, const core::RgbdFrame& f) {
    return e.color.data == f.color.data && e.depth.data == f.depth_m.data && e.color.size() == f.color.size() &&
           e.depth.size() == f.depth_m.size();
  }
  const Entry* find(const core::RgbdFrame& f) const {
    for (const auto& e : frames)
      if (is(e, f)) return &e;
    return nullptr;
  }
  Entry& entry(const core::RgbdFrame& f) {
    for (auto& e : frames)
      if (is(e, f)) return e;
    frames.push_back(Entry{f.color, f.depth_m, {}, {}, {}, {}});
    return frames.back();
  }
  bool holds(const segmentation::SkinDetector* skin) const {
    return std::any_of(held.begin(), held.end(), [&](const auto& h) { return h.get() == skin; });
  }
  SupportEntry& support(const core::RgbdFrame& f, const SupportPlaneOptions& o, long& hits) {
    Entry& e = entry(f);
    for (auto& s : e.support)
      if (same_options(s.options, o)) {
        ++hits;
        return s;
      }
    e.support.push_back(SupportEntry{o, find_support_plane(f, o), {}});
    return e.support.back();
  }
};

FrameCache::FrameCache() : impl_(std::make_unique<Impl>()) {}
FrameCache::~FrameCache() = default;

void FrameCache::hold(std::shared_ptr<const segmentation::SkinDetector> skin) {
  if (skin && !impl_->holds(skin.get())) impl_->held.push_back(std::move(skin));
}

cv::Mat FrameCache::skin_mask(const core::RgbdFrame& frame, const segmentation::SkinDetector& skin) {
  if (!impl_->holds(&skin)) return skin.detect(frame.color);
  Impl::Entry& e = impl_->entry(frame);
  for (const auto& [s, m] : e.skin)
    if (s == &skin) {
      ++hits_;
      return m;
    }
  e.skin.emplace_back(&skin, skin.detect(frame.color));
  return e.skin.back().second;
}

std::optional<SupportPlane> FrameCache::support_plane(const core::RgbdFrame& frame, const SupportPlaneOptions& options) {
  return impl_->support(frame, options, hits_).plane;
}

cv::Mat FrameCache::support_mask(const core::RgbdFrame& frame, const SupportPlaneOptions& options, double margin_m) {
  Impl::SupportEntry& s = impl_->support(frame, options, hits_);
  if (!s.plane) return {};
  for (const auto& [margin, m] : s.masks)
    if (margin == margin_m) {
      ++hits_;
      return m;
    }
  s.masks.emplace_back(margin_m, support_plane_mask(frame, *s.plane, margin_m));
  return s.masks.back().second;
}

std::optional<cv::Mat> FrameCache::first_frame_mask(const core::RgbdFrame& frame,
                                                    const segmentation::SkinDetector* skin,
                                                    const GarmentSegmentationOptions& options) {
  const Impl::Entry* e = impl_->find(frame);
  if (!e) return std::nullopt;
  for (const auto& f : e->first)
    if (f.skin == skin && same_options(f.options, options)) {
      ++hits_;
      return f.mask;
    }
  return std::nullopt;
}

void FrameCache::store_first_frame_mask(const core::RgbdFrame& frame, const segmentation::SkinDetector* skin,
                                        const GarmentSegmentationOptions& options, const cv::Mat& mask) {
  if (skin && !impl_->holds(skin)) return;
  impl_->entry(frame).first.push_back(
      Impl::FirstMask{skin, options, mask});
}

namespace {
Features copy_of(const Features& f) {
  Features out;
  out.keypoints = f.keypoints;
  out.descriptors = f.descriptors.clone();
  out.norm_type = f.norm_type;
  return out;
}
bool same_pixels(const cv::Mat& a, const cv::Mat& b) {  // a continuous
  if (a.size() != b.size() || a.type() != b.type()) return false;
  const std::size_t row = static_cast<std::size_t>(b.cols) * b.elemSize();
  for (int y = 0; y < b.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), row) != 0) return false;
  return true;
}
}  // namespace

Features FrameCache::features(const core::RgbdFrame& frame, const cv::Mat& mask, FeatureKind kind, int max_features,
                              const FeatureDetector& detector) {
  Impl::Entry& e = impl_->entry(frame);
  for (const auto& f : e.features)
    if (f.kind == kind && f.max_features == max_features && same_pixels(f.mask, mask)) {
      ++hits_;
      return copy_of(f.features);
    }
  Features computed = detector.detect(frame.color, mask);
  e.features.push_back(Impl::FeatureEntry{kind, max_features, mask.clone(), copy_of(computed)});
  return computed;
}

}  // namespace clothsense::tracking

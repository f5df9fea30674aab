#include "clothsense/tracking/garment_segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "clothsense/core/error.hpp"
#include "clothsense/geometry/order_statistics.hpp"
#include "clothsense/tracking/frame_cache.hpp"
#include "clothsense/tracking/mesh_correspondence.hpp"

namespace clothsense::tracking {

std::optional<std::string> GarmentSegmentationOptions::validate() const {
  if (auto e = graph_cut.validate()) return "graph_cut: " + *e;
  if (!(first_frame_mu_d_m >= 0)) return "first_frame_mu_d_m must be >= 0";
  if (roi_margin_px < 0) return "roi_margin_px must be >= 0";
  if (!(mu_window_m > 0)) return "mu_window_m must be positive";
  if (!(sigma_t_factor > 0)) return "sigma_t_factor must be positive";
  if (first_frame_refinements < 0 || first_frame_refinements > 20) return "first_frame_refinements must be in [0, 20]";
  if (!(first_frame_margin_m >= 0)) return "first_frame_margin_m must be >= 0";
  if (auto e = support_plane.validate()) return "support_plane: " + *e;
  if (!(support_margin_m >= 0)) return "support_margin_m must be >= 0";
  return std::nullopt;
}

double central_depth_m(const core::RgbdFrame& f, const cv::Mat& exclude) {
  if (!exclude.empty() && (exclude.type() != CV_8U || exclude.size() != f.depth_m.size()))
    throw Error("central_depth_m", "exclude must be CV_8U of the frame's size");
  const cv::Rect c(f.depth_m.cols / 3, f.depth_m.rows / 3, f.depth_m.cols / 3, f.depth_m.rows / 3);
  std::vector<float> z;
  for (int y = c.y; y < c.y + c.height; ++y)
    for (int x = c.x; x < c.x + c.width; ++x)
      if (f.depth_m.at<float>(y, x) > 0 && (exclude.empty() || !exclude.at<uchar>(y, x)))
        z.push_back(f.depth_m.at<float>(y, x));
  if (z.empty()) return 0;
  return geometry::median_in_place(z);
}

cv::Mat support_pixels(const core::RgbdFrame& frame, const GarmentSegmentationOptions& options, FrameCache* cache) {
  if (options.exclude_support == GarmentSegmentationOptions::SupportExclusion::kOff) return {};
  if (cache) return cache->support_mask(frame, options.support_plane, options.support_margin_m).clone();
  const auto plane = find_support_plane(frame, options.support_plane);
  if (!plane) return {};
  return support_plane_mask(frame, *plane, options.support_margin_m);
}

std::shared_ptr<const segmentation::SkinDetector> adapt_skin_to_first_frame(
    const std::shared_ptr<const segmentation::SkinDetector>& skin, const core::RgbdFrame& frame, int weight) {
  if (!skin || !skin->trained()) return skin;
  if (weight < 1 || weight > 1000) throw Error("adapt_skin_to_first_frame", "weight must be in [1, 1000]");
  frame.validate("adapt_skin_to_first_frame");
  auto adapted = std::make_shared<segmentation::SkinDetector>(*skin);
  const cv::Mat centre = central_prior(frame.color.size());
  const cv::Mat not_skin = cv::Mat::zeros(frame.color.size(), CV_8U);
  for (int k = 0; k < weight; ++k) adapted->add_training_image(frame.color, not_skin, centre);  // Departure (see above)
  return adapted;
}

cv::Mat central_prior(const cv::Size& size) {
  cv::Mat p = cv::Mat::zeros(size, CV_8U);
  p(cv::Rect(size.width / 3, size.height / 3, size.width / 3, size.height / 3)).setTo(255);
  return p;
}

namespace {
// The connected region of `fg` kept by GarmentSegmentationOptions::largest_component: the one overlapping `prior`
// most (when given and some region overlaps it), else the largest.
cv::Mat chosen_region(const cv::Mat& fg, const cv::Mat& prior) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(fg, labels, stats, centroids, 8, CV_32S);
  int best = 0, best_area = 0;
  for (int i = 1; i < n; ++i)
    if (stats.at<int>(i, cv::CC_STAT_AREA) > best_area) {
      best_area = stats.at<int>(i, cv::CC_STAT_AREA);
      best = i;
    }
  if (!prior.empty()) {
    // Departure from Diss §5.4.1 (see segment_garment): the region overlapping the prior most.
    std::vector<int> overlap(static_cast<std::size_t>(n), 0);
    for (int y = 0; y < labels.rows; ++y)
      for (int x = 0; x < labels.cols; ++x)
        if (prior.at<uchar>(y, x)) ++overlap[static_cast<std::size_t>(labels.at<int>(y, x))];
    int best_overlap = 0;
    for (int i = 1; i < n; ++i)
      if (overlap[static_cast<std::size_t>(i)] > best_overlap) {
        best_overlap = overlap[static_cast<std::size_t>(i)];
        best = i;
      }
  }
  return labels == best;
}
}  // namespace

cv::Mat segment_garment(const core::RgbdFrame& frame, const segmentation::SkinDetector* skin,
                        const GarmentSegmentationOptions& options, double mu_d_m, const cv::Rect& roi,
                        const cv::Mat& prior, FrameCache* cache) {
  if (!prior.empty() && (prior.type() != CV_8U || prior.size() != frame.depth_m.size()))
    throw Error("segment_garment", "prior must be CV_8U of the frame's size");
  if (auto e = options.validate()) throw Error("GarmentSegmentationOptions", *e);
  frame.validate("segment_garment");
  cv::Mat skin_mask;
  if (skin && skin->trained()) skin_mask = cache ? cache->skin_mask(frame, *skin) : skin->detect(frame.color);
  segmentation::DepthGraphCutOptions g = options.graph_cut;
  if (mu_d_m > 0) g.mu_d_m = mu_d_m;
  cv::Mat fg = segmentation::depth_graph_cut(frame.color, frame.depth_m, skin_mask, g, roi).foreground;
  if (options.exclude_support != GarmentSegmentationOptions::SupportExclusion::kOff) {
    // Departure from Diss §5.4.1 / §5.4.3 (see GarmentSegmentationOptions::exclude_support): no table top.
    if (cache) {
      // The plane's pixels over the whole frame: outside fg setting 0 changes nothing, so the same fg.
      const cv::Mat support = cache->support_mask(frame, options.support_plane, options.support_margin_m);
      if (!support.empty()) fg.setTo(0, support);
    } else if (const auto plane = find_support_plane(frame, options.support_plane)) {
      fg.setTo(0, support_plane_mask(frame, *plane, options.support_margin_m, fg));
    }
  }
  if (options.largest_component && cv::countNonZero(fg) > 0) fg = chosen_region(fg, prior);
  return fg;
}

cv::Mat segment_first_frame(const core::RgbdFrame& frame, const segmentation::SkinDetector* skin,
                            const GarmentSegmentationOptions& options, FrameCache* cache) {
  if (cache)
    if (auto m = cache->first_frame_mask(frame, skin, options)) return m->clone();
  const cv::Mat centre = central_prior(frame.depth_m.size());
  cv::Mat mask = segment_garment(frame, skin, options, options.first_frame_mu_d_m, {}, centre, cache);
  GarmentSegmentationOptions o = options;
  for (int k = 0; k < options.first_frame_refinements; ++k) {
    // Departure from Diss §5.4.1 (see first_frame_refinements): mu_d and sigma_t from the mask just cut.
    std::vector<double> z;
    for (int y = 0; y < mask.rows; y += 2)
      for (int x = 0; x < mask.cols; x += 2)
        if (mask.at<uchar>(y, x) && frame.depth_m.at<float>(y, x) > 0) z.push_back(frame.depth_m.at<float>(y, x));
    if (z.size() < 20) break;
    std::sort(z.begin(), z.end());
    const double mu = geometry::percentile_of_sorted(z, 50);  // the median
    // With w_sink = 1 - w_source a pixel is garment while |d - mu_d| < sigma_t sqrt(ln 2) [Diss Eq. 5.38]: widen
    // sigma_t so that the mask's depths (1-99 %) plus first_frame_margin_m pass, i.e. the cut may grow by the
    // margin into depth continuing the garment.
    const double reach =
        std::max(mu - geometry::percentile_of_sorted(z, 1), geometry::percentile_of_sorted(z, 99) - mu) +
        options.first_frame_margin_m;
    o.graph_cut.sigma_t_m = std::max(options.graph_cut.sigma_t_m, reach / std::sqrt(std::log(2.0)));
    const cv::Mat next = segment_garment(frame, skin, o, mu, {}, mask, cache);
    cv::Mat changed;
    cv::bitwise_xor(next, mask, changed);
    const int area = std::max(1, cv::countNonZero(mask));
    mask = next;
    if (cv::countNonZero(changed) < area / 100) break;
  }
  if (cache) cache->store_first_frame_mask(frame, skin, options, mask.clone());
  return mask;
}

double tracked_mu_d_m(const core::RgbdFrame& frame, const Eigen::Matrix3Xd& V,
                      const GarmentSegmentationOptions& options) {
  if (!options.mu_from_mesh) return 0;
  double mu = V.row(2).mean();  // Departure from Diss §5.4.1 (see GarmentSegmentationOptions::mu_from_mesh)
  if (!options.mu_from_depth_under_mesh) return mu;
  // Departure from Diss §5.4.1: the median depth this frame reads under the mesh (see mu_from_depth_under_mesh).
  const int n = static_cast<int>(V.cols());
  std::vector<float> z;
  z.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    if (!(V(2, i) > 0)) continue;
    const Eigen::Vector2d p = frame.camera.project(V.col(i));
    const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
    if (x < 0 || y < 0 || x >= frame.depth_m.cols || y >= frame.depth_m.rows) continue;
    const float d = frame.depth_m.at<float>(y, x);
    if (d > 0 && std::abs(d - mu) < options.mu_window_m) z.push_back(d);
  }
  if (z.size() * 4 >= static_cast<std::size_t>(n)) mu = geometry::median_in_place(z);  // a quarter of the mesh reads depth
  return mu;
}

cv::Rect tracked_roi(const Eigen::Matrix3Xd& V, const core::RgbdFrame& frame, int margin_px) {
  if (margin_px <= 0) return {};
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (int i = 0; i < V.cols(); ++i) {
    if (!(V(2, i) > 0)) continue;
    const Eigen::Vector2d p = frame.camera.project(V.col(i));
    x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y()), x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
  }
  if (!(x1 >= x0)) return {};
  const int m = margin_px;
  return cv::Rect(cv::Point(static_cast<int>(std::floor(x0)) - m, static_cast<int>(std::floor(y0)) - m),
                  cv::Point(static_cast<int>(std::ceil(x1)) + m + 1, static_cast<int>(std::ceil(y1)) + m + 1)) &
         cv::Rect(0, 0, frame.depth_m.cols, frame.depth_m.rows);
}

GarmentSegmentationOptions tracked_frame_options(const GarmentSegmentationOptions& options, const Eigen::Matrix3Xd& V,
                                                 bool lost) {
  GarmentSegmentationOptions seg = options;
  if (seg.exclude_support == GarmentSegmentationOptions::SupportExclusion::kWhileLost && !lost)
    seg.exclude_support = GarmentSegmentationOptions::SupportExclusion::kOff;
  if (seg.adaptive_sigma_t && V.cols() > 0) {
    // Departure from Diss §5.4.1 (see GarmentSegmentationOptions::adaptive_sigma_t): sigma_t from the mesh's depth,
    // sigma_t_factor x half the 5-95 % range of the vertex depths.
    std::vector<double> z;
    z.reserve(static_cast<std::size_t>(V.cols()));
    for (int i = 0; i < V.cols(); ++i) z.push_back(V(2, i));
    std::sort(z.begin(), z.end());
    const double half_range = 0.5 * (geometry::percentile_of_sorted(z, 95) - geometry::percentile_of_sorted(z, 5));
    seg.graph_cut.sigma_t_m = std::max(seg.graph_cut.sigma_t_m, seg.sigma_t_factor * half_range);
  }
  return seg;
}

TrackedSegmentation segment_tracked_frame(const core::RgbdFrame& frame, const segmentation::SkinDetector* skin,
                                          const GarmentSegmentationOptions& options, const TrackingMesh& mesh,
                                          bool lost, FrameCache* cache) {
  frame.validate("segment_tracked_frame");
  TrackedSegmentation out;
  out.mu_d_m = tracked_mu_d_m(frame, mesh.vertices, options);
  const cv::Rect roi = lost ? cv::Rect() : tracked_roi(mesh.vertices, frame, options.roi_margin_px);
  const cv::Mat prior = triangle_id_image(mesh.vertices, mesh.faces, frame.camera) >= 0;
  out.mask =
      segment_garment(frame, skin, tracked_frame_options(options, mesh.vertices, lost), out.mu_d_m, roi, prior, cache);
  return out;
}

}  // namespace clothsense::tracking

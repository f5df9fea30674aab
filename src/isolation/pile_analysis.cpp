#include "clothsense/isolation/pile_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <future>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "clothsense/core/error.hpp"

namespace clothsense::isolation {

std::optional<std::string> PileAnalysisOptions::validate() const {
  if (auto bad = segmentation.validate()) return "segmentation: " + *bad;
  if (auto bad = stereo.validate()) return "stereo: " + *bad;
  std::ostringstream s;
  if (!(min_region_fraction >= 0 && min_region_fraction < 1))
    s << "min_region_fraction must be in [0, 1), got " << min_region_fraction;
  else if (min_valid_px < 1) s << "min_valid_px must be >= 1, got " << min_valid_px;
  else if (!(min_clearance_px >= 0)) s << "min_clearance_px must be >= 0, got " << min_clearance_px;
  else if (grasp_window_px < 1 || grasp_window_px % 2 == 0)
    s << "grasp_window_px must be odd and positive, got " << grasp_window_px;
  else return std::nullopt;
  return s.str();
}

namespace {

enum class Path { kStereo, kRgbd };

/// Height above the table of every pixel with a depth: z_world = row 2 of T_world_camera * back_project(x, y, z).
cv::Mat height_image(const cv::Mat& depth_m, const cv::Mat& valid, const core::Camera& cam, const Eigen::Isometry3d& T) {
  cv::Mat h(depth_m.size(), CV_32F, cv::Scalar(0));
  const Eigen::Matrix3d& Rm = T.linear();
  const double r0 = Rm(2, 0), r1 = Rm(2, 1), r2 = Rm(2, 2), t = T.translation().z();
  for (int y = 0; y < depth_m.rows; ++y) {
    const float* z = depth_m.ptr<float>(y);
    const uchar* v = valid.ptr<uchar>(y);
    float* o = h.ptr<float>(y);
    const double ny = (y - cam.cy) / cam.fy;
    for (int x = 0; x < depth_m.cols; ++x)
      if (v[x]) {
        const double nx = (x - cam.cx) / cam.fx;
        o[x] = static_cast<float>(z[x] * (r0 * nx + r1 * ny + r2) + t);
      }
  }
  return h;
}

/// Median of `value` over pixels of `mask` and `valid` inside a window centred on `c`; nullopt if there are none.
std::optional<double> window_median(const cv::Mat& value, const cv::Mat& valid, const cv::Mat& labels, int label,
                                    cv::Point c, int side) {
  const int h = side / 2;
  std::vector<float> v;
  for (int y = std::max(0, c.y - h); y <= std::min(value.rows - 1, c.y + h); ++y)
    for (int x = std::max(0, c.x - h); x <= std::min(value.cols - 1, c.x + h); ++x)
      if (valid.at<uchar>(y, x) && labels.at<int>(y, x) == label) v.push_back(value.at<float>(y, x));
  if (v.empty()) return std::nullopt;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

/// Ranks the foreground regions and finds the grasp point. `value` is the disparity (stereo) or depth (RGB-D) per
/// pixel, valid where `valid` != 0; `height` (empty without a pose) the height above the table.
PileAnalysis rank_regions(segmentation::Segmentation seg, const cv::Mat& value, const cv::Mat& valid,
                          const cv::Mat& height, Path path, const core::Camera& cam, double fx_baseline,
                          const std::optional<Eigen::Isometry3d>& T_world_camera, const PileAnalysisOptions& o) {
  PileAnalysis a;
  a.image_px = static_cast<double>(seg.labels.total());
  const std::vector<segmentation::Region> fg = segmentation::foreground_regions(seg.labels, seg.count);

  // Per-label sums over valid pixels in one pass.
  std::vector<int> index(static_cast<std::size_t>(seg.count), -1);
  for (std::size_t i = 0; i < fg.size(); ++i) index[static_cast<std::size_t>(fg[i].label)] = static_cast<int>(i);
  std::vector<double> sum(fg.size(), 0.0), sum_h(fg.size(), 0.0);
  std::vector<int> n(fg.size(), 0);
  const bool with_height = !height.empty();
  for (int y = 0; y < seg.labels.rows; ++y) {
    const int* l = seg.labels.ptr<int>(y);
    const float* v = value.ptr<float>(y);
    const uchar* ok = valid.ptr<uchar>(y);
    const float* hh = with_height ? height.ptr<float>(y) : nullptr;
    for (int x = 0; x < seg.labels.cols; ++x) {
      const int i = index[static_cast<std::size_t>(l[x])];
      if (i < 0 || !ok[x]) continue;
      sum[static_cast<std::size_t>(i)] += v[x];
      if (hh) sum_h[static_cast<std::size_t>(i)] += hh[x];
      ++n[static_cast<std::size_t>(i)];
    }
  }

  const double min_area = o.min_region_fraction * a.image_px;
  for (std::size_t i = 0; i < fg.size(); ++i) {
    RankedRegion r;
    r.region = fg[i];
    r.valid_px = n[i];
    a.largest_region_fraction = std::max(a.largest_region_fraction, fg[i].area_px / a.image_px);
    if (n[i] > 0) {
      const double mean = sum[i] / n[i];
      if (path == Path::kStereo) {
        // [Diss §3.2.2]: "the relative height of each segmented region is determined by the average disparity of
        // all the pixels in the region": score = (1/|R|) sum_{p in R} d(p).
        r.mean_disparity_px = mean;
        r.mean_depth_m = mean > 0 ? fx_baseline / mean : 0.0;
        r.score = mean;
      } else {
        r.mean_depth_m = mean;
        r.score = -mean;
      }
      if (with_height) {
        r.mean_height_m = sum_h[i] / n[i];
        if (path == Path::kRgbd) r.score = *r.mean_height_m;
      }
    }
    // [Diss §3.2.2]: only "foreground regions exceeding a minimum size (0.04% of the image)" are ranked.
    r.eligible = fg[i].area_px > min_area && r.valid_px >= o.min_valid_px;
    if (r.eligible && o.min_clearance_px > 0) {
      // Beyond [Diss]: thin strips are not ranked (distance of the innermost pixel to the boundary, on the bounding
      // box with a margin so the whole boundary is seen).
      const cv::Rect box(fg[i].bbox.x - 1, fg[i].bbox.y - 1, fg[i].bbox.width + 2, fg[i].bbox.height + 2);
      const cv::Rect inside = box & cv::Rect(0, 0, seg.labels.cols, seg.labels.rows);
      const auto inner = innermost_point(segmentation::region_mask(seg.labels(inside), fg[i].label), o.grasp_distance);
      r.clearance_px = inner ? inner->clearance_px : 0.0;
      r.eligible = r.clearance_px >= o.min_clearance_px;
    }
    a.regions.push_back(r);
  }
  // [Diss §3.2.2]: "the one with the largest average disparity is then estimated as the item on top of the pile".
  for (std::size_t i = 0; i < a.regions.size(); ++i)
    if (a.regions[i].eligible && (!a.top || a.regions[i].score > a.regions[*a.top].score)) a.top = i;

  if (a.top) {
    const RankedRegion& top = a.regions[*a.top];
    const cv::Mat mask = segmentation::region_mask(seg.labels, top.region.label);
    const auto inner = innermost_point(mask, o.grasp_distance);  // [Diss §3.2.3]
    PileGrasp g;
    g.pixel = inner->pixel;
    g.clearance_px = inner->clearance_px;
    a.regions[*a.top].clearance_px = inner->clearance_px;
    const auto local = window_median(value, valid, seg.labels, top.region.label, g.pixel, o.grasp_window_px);
    if (path == Path::kStereo) {
      const double d = local.value_or(top.mean_disparity_px);
      g.depth_m = fx_baseline / d;  // z = f B / d
    } else {
      g.depth_m = local.value_or(top.mean_depth_m);
    }
    g.point_camera_m = cam.back_project(g.pixel.x, g.pixel.y, g.depth_m);
    if (T_world_camera) g.point_world_m = *T_world_camera * g.point_camera_m;
    a.grasp = g;
  }
  a.segmentation = std::move(seg);
  return a;
}

void check_color(const cv::Mat& image, const char* what, const core::Camera& cam) {
  if (image.empty()) throw Error("pile analysis", std::string(what) + " image is empty");
  if (image.type() != CV_8UC3 && image.type() != CV_8UC1)
    throw Error("pile analysis", std::string(what) + " image must be 8-bit BGR or grey");
  if (image.cols != cam.width || image.rows != cam.height) {
    std::ostringstream s;
    s << what << " image " << image.cols << "x" << image.rows << " does not match the calibration's " << cam.width
      << "x" << cam.height;
    throw Error("pile analysis", s.str());
  }
}

}  // namespace

PileAnalysis analyze_stereo_pile(const cv::Mat& left, const cv::Mat& right, const stereo::StereoCalibration& calib,
                                 const PileAnalysisOptions& options) {
  if (auto bad = options.validate()) throw Error("pile analysis options", *bad);
  if (auto bad = calib.validate()) throw Error("stereo calibration", *bad);
  check_color(left, "left", calib.camera);
  check_color(right, "right", calib.camera);
  stereo::BlockMatchingOptions bm = options.stereo;
  if (options.use_rig_range) {
    bm.min_disparity = calib.min_disparity;
    bm.num_disparities = calib.num_disparities;
  }
  segmentation::Segmentation seg;
  stereo::DisparityMap disp;
  if (options.parallel_stages) {
    auto segmented = std::async(std::launch::async, [&] { return segmentation::segment_graph(left, options.segmentation); });
    disp = stereo::match_blocks(left, right, bm);  // [Diss §3.2.2]
    seg = segmented.get();                         // [Diss §3.2.1]; rethrows its error, if any
  } else {
    seg = segmentation::segment_graph(left, options.segmentation);  // [Diss §3.2.1]
    disp = stereo::match_blocks(left, right, bm);                   // [Diss §3.2.2]
  }
  // A disparity of 0 is a point at infinity: no height.
  cv::Mat valid = disp.valid & (disp.disparity_px > 0);
  cv::Mat height;
  const double fB = calib.camera.fx * calib.baseline_m;
  if (calib.T_world_camera) {
    cv::Mat depth(disp.disparity_px.size(), CV_32F, cv::Scalar(0));
    cv::divide(fB, disp.disparity_px, depth);
    depth.setTo(0, ~valid);
    height = height_image(depth, valid, calib.camera, *calib.T_world_camera);
  }
  PileAnalysis a = rank_regions(std::move(seg), disp.disparity_px, valid, height, Path::kStereo, calib.camera, fB,
                                calib.T_world_camera, options);
  a.disparity = std::move(disp);
  return a;
}

PileAnalysis analyze_rgbd_pile(const core::RgbdFrame& frame, const std::optional<Eigen::Isometry3d>& T_world_camera,
                               const PileAnalysisOptions& options) {
  if (auto bad = options.validate()) throw Error("pile analysis options", *bad);
  frame.validate("overhead RGB-D frame");
  segmentation::Segmentation seg = segmentation::segment_graph(frame.color, options.segmentation);  // [Diss §3.2.1]
  const cv::Mat valid = frame.depth_m > 0;
  cv::Mat height;
  if (T_world_camera) height = height_image(frame.depth_m, valid, frame.camera, *T_world_camera);
  return rank_regions(std::move(seg), frame.depth_m, valid, height, Path::kRgbd, frame.camera, 0.0, T_world_camera,
                      options);
}

PileAnalysis analyze_pile(const OverheadImages& images, const PileAnalysisOptions& options) {
  if (images.rgbd) return analyze_rgbd_pile(*images.rgbd, images.T_world_camera, options);
  if (!images.calibration) throw Error("pile analysis", "stereo images without a calibration");
  return analyze_stereo_pile(images.left, images.right, *images.calibration, options);
}

cv::Mat draw_pile_analysis(const cv::Mat& image, const PileAnalysis& a) {
  if (image.empty()) throw Error("pile analysis overlay", "empty image");
  cv::Mat out;
  if (image.channels() == 1) cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  else out = image.clone();
  if (out.size() != a.segmentation.labels.size()) throw Error("pile analysis overlay", "image size differs from the analysis");
  if (const RankedRegion* top = a.top_region()) {
    const cv::Mat mask = segmentation::region_mask(a.segmentation.labels, top->region.label);
    cv::Mat tint(out.size(), CV_8UC3, cv::Scalar(0, 200, 255));
    cv::Mat blended;
    cv::addWeighted(out, 0.5, tint, 0.5, 0, blended);
    blended.copyTo(out, mask);
  }
  segmentation::draw_region_boundaries(out, a.segmentation.labels, cv::Scalar(255, 255, 255));
  if (a.grasp) {
    const int r = std::max(3, out.cols / 100);
    cv::circle(out, a.grasp->pixel, r + 2, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA);
    cv::circle(out, a.grasp->pixel, r, cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_AA);
  }
  return out;
}

}  // namespace clothsense::isolation

#include "clothsense/isolation/pile_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <future>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "clothsense/core/error.hpp"

namespace clothsense::isolation {

stereo::BlockMatchingOptions filtered_stereo_options() {
  stereo::BlockMatchingOptions o;  // StereoBM, 11x11, gain matching, left-right check within 1 px [Diss §3.2.2]
  // Beyond [Diss]: StereoBM's filters. A textureless window matches anywhere; the uniqueness test drops a best cost
  // that does not beat every disparity more than 1 px away by 15 %, the speckle filter drops islands of fewer than
  // 100 px whose disparities stay within 2 px (what is left of such guesses).
  o.uniqueness_ratio = 15;
  o.speckle_window_px = 100;
  o.speckle_range_px = 2;
  return o;
}

PileAnalysisOptions PileAnalysisOptions::diss() {
  PileAnalysisOptions o;
  o.segmentation = segmentation::GraphSegmentationOptions{};  // [Diss §3.2.1]: k = 500 at 320x240
  // [Diss §3.2.2]: 11x11 SAD, gain matching, left-right check, every consistent disparity kept (no filters).
  // Departure: on OpenCV's StereoBM, which matches x-Sobel-prefiltered images, not grey levels (engine sad is the
  // SAD to the letter, kept as the reference).
  o.stereo = stereo::BlockMatchingOptions{};
  o.min_region_fraction = 0.0004;             // [Diss §3.2.2]: "exceeding a minimum size (0.04 % of the image)"
  o.min_valid_px = 1;                         // [Diss §3.2.2]: the mean of "all the pixels in the region"
  o.min_clearance_px = 0;                     // [Diss §3.2.2] ranks every foreground region over the minimum size
  o.grasp_distance = BoundaryDistance::kChamfer;  // [Diss §3.2.3]: "chamfering"
  o.support.enabled = false;                  // [Diss §3.2.1]: foreground = segments not touching the border
  return o;
}

std::optional<std::string> SupportForegroundOptions::validate() const {
  std::ostringstream s;
  if (!(min_height_m >= 0 && min_height_m < 1)) s << "min_height_m must be in [0, 1) m, got " << min_height_m;
  else if (!(min_above_fraction > 0 && min_above_fraction <= 1))
    s << "min_above_fraction must be in (0, 1], got " << min_above_fraction;
  else if (!(min_region_fraction >= 0 && min_region_fraction < 1))
    s << "min_region_fraction must be in [0, 1), got " << min_region_fraction;
  else if (!(min_clearance_m >= 0 && min_clearance_m < 1)) s << "min_clearance_m must be in [0, 1) m, got " << min_clearance_m;
  else if (!(inlier_m > 0 && inlier_m < 1)) s << "inlier_m must be in (0, 1) m, got " << inlier_m;
  else if (iterations < 1 || iterations > 100000) s << "iterations must be in [1, 100000], got " << iterations;
  else if (stride_px < 1 || stride_px > 1000) s << "stride_px must be in [1, 1000], got " << stride_px;
  else if (!(min_inlier_fraction >= 0 && min_inlier_fraction <= 1))
    s << "min_inlier_fraction must be in [0, 1], got " << min_inlier_fraction;
  else return std::nullopt;
  return s.str();
}

std::optional<std::string> PileAnalysisOptions::validate() const {
  if (auto bad = segmentation.validate()) return "segmentation: " + *bad;
  if (auto bad = stereo.validate()) return "stereo: " + *bad;
  if (auto bad = support.validate()) return "support: " + *bad;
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

const char* no_top_reason_key(NoTopReason reason) {
  switch (reason) {
    case NoTopReason::kNone: return "";
    case NoTopReason::kNoForeground: return "no_foreground";
    case NoTopReason::kTooSmall: return "too_small";
    case NoTopReason::kNoDepth: return "no_depth";
    case NoTopReason::kTooThin: return "too_thin";
  }
  return "";
}

namespace {

enum class Path { kStereo, kRgbd };

/// The table z_world = 0 in the camera frame: height(X) = row 2 of (R X + t) = R.row(2) . X + t_z.
geometry::Plane table_plane_of(const Eigen::Isometry3d& T_world_camera) {
  geometry::Plane p;
  p.normal = T_world_camera.linear().row(2).transpose();
  p.offset = T_world_camera.translation().z();
  return p;
}

/// Height above `plane` (camera frame) of every pixel with a depth: plane.distance(back_project(x, y, z)).
cv::Mat height_image(const cv::Mat& depth_m, const cv::Mat& valid, const core::Camera& cam, const geometry::Plane& p) {
  cv::Mat h(depth_m.size(), CV_32F, cv::Scalar(0));
  const double r0 = p.normal.x(), r1 = p.normal.y(), r2 = p.normal.z(), t = p.offset;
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

/// The support plane fitted to the depth (geometry::fit_depth_plane, as unfolding::fit_table_plane) on every
/// stride-th pixel (stride scaled to the image width, so a 1280-wide frame samples as many points as a 640-wide one),
/// hypotheses scored on ~3000 of them (as tracking::find_support_plane does), two least-squares refinements on all,
/// the camera on the positive side. nullopt below min_inlier_fraction.
std::optional<std::pair<geometry::Plane, double>> fit_support_plane(const core::RgbdFrame& f,
                                                                    const SupportForegroundOptions& o) {
  const int stride = std::max(1, static_cast<int>(std::lround(o.stride_px * f.depth_m.cols / 640.0)));
  geometry::PlaneRansacOptions ransac;
  ransac.inlier_m = o.inlier_m;
  ransac.iterations = o.iterations;
  ransac.seed = o.seed;
  ransac.max_scored_points = 3000;  // as tracking::find_support_plane
  ransac.refinements = 2;
  int n = 0;
  const auto fit = geometry::fit_depth_plane(f.depth_m, f.camera, stride, ransac, &n);
  if (!fit) return std::nullopt;
  const double fraction = static_cast<double>(fit->inliers) / static_cast<double>(n);
  if (fraction < o.min_inlier_fraction) return std::nullopt;
  return std::make_pair(fit->plane, fraction);  // distance(camera centre) = offset > 0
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

/// Which segments are foreground: [Diss §3.2.1]'s (off the border), those above the support plane, or every one with
/// depth (support-plane foreground asked for, but no plane found: the pile fills the view).
enum class Foreground { kOffBorder, kAbovePlane, kAll };

/// What the ranking reads: per pixel the disparity (stereo) or depth (RGB-D) `value`, valid where `valid` != 0, and
/// the height above the support plane (`height`, empty without a plane); the camera and, for stereo, f B.
struct RankInput {
  cv::Mat value, valid, height;
  Path path = Path::kStereo;
  core::Camera camera;
  double fx_baseline = 0;
  std::optional<Eigen::Isometry3d> T_world_camera;
  Foreground foreground = Foreground::kOffBorder;
  bool border_allowed() const { return foreground != Foreground::kOffBorder; }
};

/// Per-label sums over the valid pixels, in raster order: value, height, count, count higher than `min_height_m`.
struct LabelSums {
  std::vector<double> sum, sum_h;
  std::vector<int> n, n_above;
};

LabelSums label_sums(const cv::Mat& labels, int count, const RankInput& in, double min_height_m) {
  const auto c = static_cast<std::size_t>(count);
  LabelSums s{std::vector<double>(c, 0.0), std::vector<double>(c, 0.0), std::vector<int>(c, 0), std::vector<int>(c, 0)};
  const bool with_height = !in.height.empty();
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const float* v = in.value.ptr<float>(y);
    const uchar* ok = in.valid.ptr<uchar>(y);
    const float* hh = with_height ? in.height.ptr<float>(y) : nullptr;
    for (int x = 0; x < labels.cols; ++x) {
      if (!ok[x]) continue;
      const auto i = static_cast<std::size_t>(l[x]);
      s.sum[i] += v[x];
      if (hh) {
        s.sum_h[i] += hh[x];
        s.n_above[i] += hh[x] > min_height_m;
      }
      ++s.n[i];
    }
  }
  return s;
}

/// The foreground segments, in label order: [Diss §3.2.1] "those that do not touch the boundary of the image"; or,
/// beyond [Diss] with a support plane, those with at least min_above_fraction of their depth pixels above it; or
/// every segment with depth.
std::vector<segmentation::Region> foreground_of(const segmentation::Segmentation& seg, const LabelSums& s,
                                                const RankInput& in, const SupportForegroundOptions& o) {
  if (in.foreground == Foreground::kOffBorder) return segmentation::foreground_regions(seg.labels, seg.count);
  std::vector<segmentation::Region> fg;
  for (const segmentation::Region& r : segmentation::region_statistics(seg.labels, seg.count)) {
    const auto i = static_cast<std::size_t>(r.label);
    const bool above = in.foreground == Foreground::kAll || s.n_above[i] >= o.min_above_fraction * s.n[i];
    if (r.area_px > 0 && s.n[i] > 0 && above) fg.push_back(r);
  }
  return fg;
}

/// How many foreground regions passed each test in turn (for the reason when none is ranked).
struct Passed {
  int size = 0, depth = 0, clearance = 0;
};

/// One foreground region's means, score and eligibility.
RankedRegion rank_one(const segmentation::Region& region, const LabelSums& s, const cv::Mat& labels,
                      const RankInput& in, const PileAnalysisOptions& o, double min_area, Passed& passed) {
  const auto i = static_cast<std::size_t>(region.label);
  RankedRegion r;
  r.region = region;
  r.valid_px = s.n[i];
  if (s.n[i] > 0) {
    const double mean = s.sum[i] / s.n[i];
    if (in.path == Path::kStereo) {
      // [Diss §3.2.2]: "the relative height of each segmented region is determined by the average disparity of
      // all the pixels in the region": score = (1/|R|) sum_{p in R} d(p).
      r.mean_disparity_px = mean;
      r.mean_depth_m = mean > 0 ? in.fx_baseline / mean : 0.0;
      r.score = mean;
    } else {
      r.mean_depth_m = mean;
      r.score = -mean;
    }
    if (!in.height.empty()) {
      r.mean_height_m = s.sum_h[i] / s.n[i];
      if (in.path == Path::kRgbd) r.score = *r.mean_height_m;
      if (in.foreground == Foreground::kAbovePlane) r.above_fraction = static_cast<double>(s.n_above[i]) / s.n[i];
    }
  }
  // [Diss §3.2.2]: only "foreground regions exceeding a minimum size (0.04% of the image)" are ranked.
  const bool big = region.area_px > min_area;
  passed.size += big;
  r.eligible = big && r.valid_px >= o.min_valid_px;
  passed.depth += r.eligible;
  double min_clearance_px = o.min_clearance_px;
  if (in.border_allowed() && r.mean_depth_m > 0)  // a gripper-sized clearance: d [m] = clearance [px] z / fx
    min_clearance_px = std::max(min_clearance_px, o.support.min_clearance_m * in.camera.fx / r.mean_depth_m);
  if (r.eligible && min_clearance_px > 0) {
    // Beyond [Diss]: thin strips are not ranked (distance of the innermost pixel to the boundary, on the bounding
    // box with a margin so the whole boundary is seen).
    const cv::Rect box(region.bbox.x - 1, region.bbox.y - 1, region.bbox.width + 2, region.bbox.height + 2);
    const cv::Rect inside = box & cv::Rect(0, 0, labels.cols, labels.rows);
    const auto inner = innermost_point(segmentation::region_mask(labels(inside), region.label), o.grasp_distance);
    r.clearance_px = inner ? inner->clearance_px : 0.0;
    r.eligible = r.clearance_px >= min_clearance_px;
  }
  passed.clearance += r.eligible;
  return r;
}

/// Why no region was ranked, from the counts of the tests passed.
void explain_no_top(PileAnalysis& a, std::size_t foreground, const Passed& p, const RankInput& in,
                    const PileAnalysisOptions& o, double min_fraction) {
  std::ostringstream s;
  if (foreground == 0) {
    a.no_top = NoTopReason::kNoForeground;
    if (in.foreground == Foreground::kAll)
      s << "no segment has depth";
    else if (in.foreground == Foreground::kAbovePlane)
      s << "no segment lies above the support plane (" << o.support.min_above_fraction * 100
        << " % of its depth pixels more than " << o.support.min_height_m * 1000 << " mm above it)";
    else
      s << "every segment touches the image border";
  } else if (p.size == 0) {
    a.no_top = NoTopReason::kTooSmall;
    s << "every foreground region is at most " << min_fraction * 100 << " % of the image (the largest: "
      << a.largest_region_fraction * 100 << " %)";
  } else if (p.depth == 0) {
    a.no_top = NoTopReason::kNoDepth;
    s << "no foreground region of the minimum size has " << o.min_valid_px << " pixels with "
      << (in.path == Path::kStereo ? "a disparity" : "depth");
  } else {
    a.no_top = NoTopReason::kTooThin;
    s << "every foreground region of the minimum size is thinner than " << o.min_clearance_px << " px";
    if (in.border_allowed()) s << " or " << o.support.min_clearance_m * 100 << " cm";
  }
  a.no_top_message = s.str();
}

/// The grasp point of the top region [Diss §3.2.3] and its depth.
PileGrasp grasp_of(PileAnalysis& a, const segmentation::Segmentation& seg, const RankInput& in,
                   const PileAnalysisOptions& o) {
  RankedRegion& top = a.regions[*a.top];
  const cv::Mat mask = segmentation::region_mask(seg.labels, top.region.label);
  const auto inner = innermost_point(mask, o.grasp_distance);  // [Diss §3.2.3]
  PileGrasp g;
  g.pixel = inner->pixel;
  g.clearance_px = inner->clearance_px;
  top.clearance_px = inner->clearance_px;
  const auto local = window_median(in.value, in.valid, seg.labels, top.region.label, g.pixel, o.grasp_window_px);
  if (in.path == Path::kStereo) {
    const double d = local.value_or(top.mean_disparity_px);
    g.depth_m = in.fx_baseline / d;  // z = f B / d
  } else {
    g.depth_m = local.value_or(top.mean_depth_m);
  }
  g.point_camera_m = in.camera.back_project(g.pixel.x, g.pixel.y, g.depth_m);
  if (in.T_world_camera) g.point_world_m = *in.T_world_camera * g.point_camera_m;
  return g;
}

/// Ranks the foreground regions and finds the grasp point.
PileAnalysis rank_regions(segmentation::Segmentation seg, const RankInput& in, const PileAnalysisOptions& o) {
  PileAnalysis a;
  a.image_px = static_cast<double>(seg.labels.total());
  const LabelSums sums = label_sums(seg.labels, seg.count, in, o.support.min_height_m);
  const std::vector<segmentation::Region> fg = foreground_of(seg, sums, in, o.support);
  const double min_fraction = in.border_allowed() ? o.support.min_region_fraction : o.min_region_fraction;
  Passed passed;
  for (const segmentation::Region& region : fg) {
    a.largest_region_fraction = std::max(a.largest_region_fraction, region.area_px / a.image_px);
    a.regions.push_back(rank_one(region, sums, seg.labels, in, o, min_fraction * a.image_px, passed));
  }
  // [Diss §3.2.2]: "the one with the largest average disparity is then estimated as the item on top of the pile".
  for (std::size_t i = 0; i < a.regions.size(); ++i)
    if (a.regions[i].eligible && (!a.top || a.regions[i].score > a.regions[*a.top].score)) a.top = i;
  if (a.top) a.grasp = grasp_of(a, seg, in, o);
  else explain_no_top(a, fg.size(), passed, in, o, min_fraction);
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
    if (bm.engine != stereo::StereoEngine::sad && bm.num_disparities % 16 != 0) {
      // OpenCV's engines search whole groups of 16 disparities: widen the range to the next multiple of 16, below the
      // rig's smallest disparity where there is room (surfaces farther than it: the searched area stays the same).
      const int extra = 16 - bm.num_disparities % 16, below = std::min(extra, bm.min_disparity);
      bm.min_disparity -= below;
      bm.num_disparities += extra;
    }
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
  RankInput in{disp.disparity_px, valid, cv::Mat(), Path::kStereo, calib.camera, calib.camera.fx * calib.baseline_m,
                calib.T_world_camera};
  if (calib.T_world_camera) {
    cv::Mat depth(disp.disparity_px.size(), CV_32F, cv::Scalar(0));
    cv::divide(in.fx_baseline, disp.disparity_px, depth);
    depth.setTo(0, ~valid);
    in.height = height_image(depth, valid, calib.camera, table_plane_of(*calib.T_world_camera));
  }
  PileAnalysis a = rank_regions(std::move(seg), in, options);
  a.disparity = std::move(disp);
  return a;
}

PileAnalysis analyze_rgbd_pile(const core::RgbdFrame& frame, const std::optional<Eigen::Isometry3d>& T_world_camera,
                               const PileAnalysisOptions& options) {
  if (auto bad = options.validate()) throw Error("pile analysis options", *bad);
  frame.validate("overhead RGB-D frame");
  segmentation::Segmentation seg = segmentation::segment_graph(frame.color, options.segmentation);  // [Diss §3.2.1]
  RankInput in{frame.depth_m, frame.depth_m > 0, cv::Mat(), Path::kRgbd, frame.camera, 0.0, T_world_camera};
  std::optional<geometry::Plane> plane;
  SupportSource source = SupportSource::kNone;
  std::optional<double> inlier_fraction;
  if (T_world_camera) {
    plane = table_plane_of(*T_world_camera);
    source = SupportSource::kPose;
  } else if (options.support.enabled) {
    if (auto fit = fit_support_plane(frame, options.support)) {
      plane = fit->first;
      inlier_fraction = fit->second;
      source = SupportSource::kFitted;
    }
  }
  if (plane) in.height = height_image(frame.depth_m, in.valid, frame.camera, *plane);
  if (options.support.enabled) in.foreground = plane ? Foreground::kAbovePlane : Foreground::kAll;
  PileAnalysis a = rank_regions(std::move(seg), in, options);
  a.support_source = source;
  a.support_plane_camera = plane;
  a.support_inlier_fraction = inlier_fraction;
  return a;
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

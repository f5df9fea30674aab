#include "clothsense/tracking/feature_correspondence.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/tracking/mesh_correspondence.hpp"
#include "clothsense/tracking/tracking_mesh.hpp"

namespace clothsense::tracking {

namespace {

class OpenCvDetector : public FeatureDetector {
 public:
  OpenCvDetector(cv::Ptr<cv::Feature2D> f, std::string name, int norm) : f_(std::move(f)), name_(std::move(name)), norm_(norm) {}
  Features detect(const cv::Mat& image, const cv::Mat& mask) const override {
    if (image.empty()) throw Error("FeatureDetector::detect", "empty image");
    cv::Mat gray = image;
    if (image.channels() == 3) cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    Features out;
    out.norm_type = norm_;
    // Detect inside the mask's bounding box only: the garment is a part of the frame.
    cv::Rect roi(0, 0, gray.cols, gray.rows);
    if (!mask.empty()) {
      roi = cv::boundingRect(mask);
      if (roi.area() == 0) return out;
      const int pad = 16;
      roi = cv::Rect(roi.x - pad, roi.y - pad, roi.width + 2 * pad, roi.height + 2 * pad) & cv::Rect(0, 0, gray.cols, gray.rows);
    }
    f_->detectAndCompute(gray(roi), mask.empty() ? cv::noArray() : cv::InputArray(mask(roi)), out.keypoints,
                         out.descriptors);
    for (auto& k : out.keypoints) k.pt += cv::Point2f(static_cast<float>(roi.x), static_cast<float>(roi.y));
    return out;
  }
  std::string name() const override { return name_; }

 private:
  cv::Ptr<cv::Feature2D> f_;
  std::string name_;
  int norm_;
};

}  // namespace

FeatureKind feature_kind_from_string(const std::string& name) {
  if (name == "sift") return FeatureKind::kSift;
  if (name == "orb") return FeatureKind::kOrb;
  throw Error("feature detector", "unknown kind '" + name + "' (expected sift or orb)");
}

std::unique_ptr<FeatureDetector> make_feature_detector(FeatureKind kind, int max_features) {
  if (max_features < 0) throw Error("make_feature_detector", "max_features must be >= 0");
  // Departure from Diss §5.2.2.2: SIFT instead of SURF (SURF is not in Debian's OpenCV).
  if (kind == FeatureKind::kSift)
    return std::make_unique<OpenCvDetector>(cv::SIFT::create(max_features), "sift", cv::NORM_L2);
  return std::make_unique<OpenCvDetector>(cv::ORB::create(max_features > 0 ? max_features : 1000), "orb",
                                          cv::NORM_HAMMING);
}

std::optional<std::string> MatchOptions::validate() const {
  if (!(keep_fraction > 0 && keep_fraction <= 1)) return "keep_fraction must be in (0, 1]";
  if (!(gate_radius_px > 0)) return "gate_radius_px must be positive";
  if (!(ransac_affine_px >= 0)) return "ransac_affine_px must be >= 0 (0 = off)";
  return std::nullopt;
}

std::vector<cv::DMatch> match_features(const Features& previous, const Features& current, const MatchOptions& options) {
  if (auto err = options.validate()) throw Error("MatchOptions", *err);
  std::vector<cv::DMatch> matches;
  if (previous.size() == 0 || current.size() == 0) return matches;
  if (previous.descriptors.cols != current.descriptors.cols || previous.descriptors.type() != current.descriptors.type())
    throw Error("match_features", "descriptor types differ between frames");
  const double r2 = options.gate_radius_px * options.gate_radius_px;
  for (int i = 0; i < static_cast<int>(previous.size()); ++i) {
    const cv::Point2f p = previous.keypoints[static_cast<std::size_t>(i)].pt;
    double best = std::numeric_limits<double>::infinity();
    int best_j = -1;
    for (int j = 0; j < static_cast<int>(current.size()); ++j) {
      const cv::Point2f d = current.keypoints[static_cast<std::size_t>(j)].pt - p;
      if (static_cast<double>(d.x) * d.x + static_cast<double>(d.y) * d.y > r2) continue;  // gated radius
      // [Diss §5.2.2.2] Euclidean distance of the descriptors; the minimum is the match
      const double dist = cv::norm(previous.descriptors.row(i), current.descriptors.row(j), previous.norm_type);
      if (dist < best) {
        best = dist;
        best_j = j;
      }
    }
    if (best_j >= 0) matches.emplace_back(i, best_j, static_cast<float>(best));
  }
  // [Diss §5.2.2.2] only the top fifty percent by descriptor distance are kept
  std::stable_sort(matches.begin(), matches.end(),
                   [](const cv::DMatch& a, const cv::DMatch& b) { return a.distance < b.distance; });
  const auto keep = static_cast<std::size_t>(std::ceil(options.keep_fraction * static_cast<double>(matches.size())));
  matches.resize(std::min(keep, matches.size()));
  if (options.ransac_affine_px > 0 && matches.size() >= 6) {
    // Departure from Diss §5.2.2.2 (see MatchOptions::ransac_affine_px): geometric check of the matches.
    std::vector<cv::Point2f> a, b;
    for (const auto& m : matches) {
      a.push_back(previous.keypoints[static_cast<std::size_t>(m.queryIdx)].pt);
      b.push_back(current.keypoints[static_cast<std::size_t>(m.trainIdx)].pt);
    }
    std::vector<uchar> inlier;
    // Fixed RANSAC settings (OpenCV's defaults spelled out); OpenCV seeds its own generator, so the result is
    // the same on every run.
    const cv::Mat A = cv::estimateAffine2D(a, b, inlier, cv::RANSAC, options.ransac_affine_px, 2000, 0.99, 10);
    if (!A.empty() && inlier.size() == matches.size()) {
      std::vector<cv::DMatch> kept;
      for (std::size_t k = 0; k < matches.size(); ++k)
        if (inlier[k]) kept.push_back(matches[k]);
      matches.swap(kept);
    }
  }
  return matches;
}

std::vector<Correspondence> build_correspondences(const Features& previous, const Features& current,
                                                  const std::vector<cv::DMatch>& matches,
                                                  const Eigen::Matrix3Xd& V_prev,
                                                  const std::vector<std::array<int, 3>>& faces,
                                                  const core::Camera& camera, const cv::Mat& depth_m,
                                                  const cv::Mat& mask) {
  if (matches.empty()) return {};
  std::vector<cv::Point2f> p, q;
  p.reserve(matches.size());
  q.reserve(matches.size());
  for (const auto& m : matches) {
    p.push_back(previous.keypoints[static_cast<std::size_t>(m.queryIdx)].pt);
    q.push_back(current.keypoints[static_cast<std::size_t>(m.trainIdx)].pt);
  }
  return correspondences_from_points(p, q, triangle_id_image(V_prev, faces, camera), V_prev, faces, camera, depth_m,
                                     mask);
}

}  // namespace clothsense::tracking

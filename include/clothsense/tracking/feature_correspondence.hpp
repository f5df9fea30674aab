#pragma once
/// \file feature_correspondence.hpp
/// Sparse correspondences between consecutive frames for the correspondence term [Diss §5.2.2]:
/// features detected on the garment, putatively matched by minimum descriptor distance, the best 50 % kept,
/// matches gated to a radius around their previous position [Diss §5.2.2.2]; each previous feature tied to
/// its triangle of the previous mesh by barycentric coordinates [Diss §5.2.2.1, Eq. 5.11].
///
/// Departure from Diss §5.2.2.2: SIFT [Lowe04] instead of SURF [Bay06] (SURF lives in opencv_contrib's
/// non-free xfeatures2d, which Debian's OpenCV does not ship). Detectors sit behind FeatureDetector, so
/// ORB (or SURF where available) plugs in the same way.

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/camera.hpp"
#include "clothsense/tracking/energy_terms.hpp"
#include "clothsense/tracking/mesh_correspondence.hpp"

namespace clothsense::tracking {

/// Keypoints and their descriptors (one row per keypoint).
struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  int norm_type = cv::NORM_L2;  ///< cv::NORM_L2 (SIFT) or cv::NORM_HAMMING (ORB)
  std::size_t size() const { return keypoints.size(); }
};

class FeatureDetector {
 public:
  virtual ~FeatureDetector() = default;
  /// Features of a BGR or grey image inside `mask` (CV_8U non-zero, or empty = everywhere).
  virtual Features detect(const cv::Mat& image, const cv::Mat& mask) const = 0;
  virtual std::string name() const = 0;
};

enum class FeatureKind { kSift, kOrb };
/// "sift" / "orb" -> kind; throws clothsense::Error for anything else.
FeatureKind feature_kind_from_string(const std::string& name);
/// `max_features` 0 = the detector's default (SIFT: all; ORB: 1000).
std::unique_ptr<FeatureDetector> make_feature_detector(FeatureKind kind, int max_features = 0);

struct MatchOptions {
  double keep_fraction = 0.5;    ///< best fraction of matches kept by descriptor distance [Diss §5.2.2.2: 50 %]
  double gate_radius_px = 40.0;  ///< a match must lie within this distance of its previous position [px]
  /// Departure from Diss §5.2.2.2 (an option; 0 = off = [Diss], the default): after the 50 % cut, keep only the
  /// matches within this distance [px] of a 2-D affine motion fitted to them by RANSAC (drops matches on repeated
  /// print or travelling folds). Needs at least 6 matches, else all are kept.
  double ransac_affine_px = 0.0;
  std::optional<std::string> validate() const;
};

/// For every previous feature, the current feature of minimum descriptor distance among those within the
/// gate radius [Diss §5.2.2.2]; then the best keep_fraction of those matches (then the RANSAC affine check, if on).
/// queryIdx = previous,
/// trainIdx = current. Sorted by distance.
std::vector<cv::DMatch> match_features(const Features& previous, const Features& current, const MatchOptions& options);

/// Correspondences for Psi_C: each match's previous keypoint tied to the previous mesh V_prev by barycentric
/// coordinates in its projected triangle [Diss Eq. 5.11]; its target c is the current keypoint back-projected
/// with the current depth (CV_32F, only where `mask` is set and depth is valid). Matches whose previous
/// keypoint falls on no triangle or whose current keypoint has no depth are dropped.
std::vector<Correspondence> build_correspondences(const Features& previous, const Features& current,
                                                  const std::vector<cv::DMatch>& matches,
                                                  const Eigen::Matrix3Xd& V_prev,
                                                  const std::vector<std::array<int, 3>>& faces,
                                                  const core::Camera& camera, const cv::Mat& depth_m,
                                                  const cv::Mat& mask);

}  // namespace clothsense::tracking

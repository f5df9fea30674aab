#pragma once
/// \file hanging_dataset.hpp
/// Views of hanging garments read from a labelled dataset folder (`index.json`, kind "hanging"),
/// turned into the features of [Diss §3.3.1].

#include <optional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "clothsense/classification/hanging_protocols.hpp"
#include "clothsense/core/progress.hpp"
#include "clothsense/features/silhouette.hpp"

namespace clothsense::classification {

/// Where a view's silhouette comes from.
enum class HangingSilhouetteSource {
  kBackgroundSubtraction,  ///< [Diss §3.3.1]: the image minus the background image (or the plain backdrop's border colour)
  kGroundTruthMask,        ///< the dataset's true silhouette (files role "silhouette", non-zero = cloth): an upper bound
};

struct HangingViewOptions {
  HangingSilhouetteSource source = HangingSilhouetteSource::kBackgroundSubtraction;
  features::SilhouetteOptions silhouette;
  features::SilhouetteFeatureOptions features;
  /// Beyond [Diss]: rescale each view about the principal point by z / normalise_distance_m, z the
  /// median depth of its silhouette, so every view looks as if taken from one distance (pixel areas
  /// and edge distances become comparable when the camera backs off to fit a long item). Needs the
  /// view's depth image and camera; 0 = off, as [Diss] (a fixed camera, pixels as they come).
  double normalise_distance_m = 0;
  std::optional<std::string> validate() const;
};

/// What a view brings: colour, optionally the empty scene and depth (for normalise_distance_m).
struct HangingViewImages {
  cv::Mat color;       ///< CV_8UC3
  cv::Mat background;  ///< CV_8UC3 or empty (plain backdrop estimated from the border)
  cv::Mat depth_m;     ///< CV_32F metres or empty
  double fx = 0, cx = 0, cy = 0;  ///< camera focal length and principal point [px] (for depth use)
};

/// The features of one view from its colour image (CV_8UC3). `background` (CV_8UC3, same size) is
/// the empty scene; when empty, the plain backdrop is estimated from the image border
/// (features::estimate_plain_background). Throws clothsense::Error on bad images or options.
features::SilhouetteFeatures hanging_view_features(const cv::Mat& color, const cv::Mat& background,
                                                   const HangingViewOptions& options = {});

/// The general form: also returns the silhouette it used (for figures; after rescaling, if any).
/// Throws clothsense::Error when normalise_distance_m is set but the view has no depth or camera.
features::SilhouetteFeatures hanging_view_features(const HangingViewImages& view, const HangingViewOptions& options,
                                                   cv::Mat* silhouette = nullptr);

/// A dataset of views: labels and features, index-aligned, in index.json order.
struct HangingDataset {
  std::vector<HangingViewLabel> labels;
  std::vector<features::SilhouetteFeatures> features;
  std::vector<std::string> color_files;       ///< the colour image of each view
  std::vector<std::string> background_files;  ///< its background image ("" = none: plain backdrop estimated)
  std::vector<double> silhouette_iou;         ///< silhouette used vs the true one (NaN when there is none)
  std::size_t size() const { return labels.size(); }
};

/// Reads DIR/index.json (core::read_dataset_index) and computes every item's features. Each item
/// needs files "color"; "background" is used when present (else the plain backdrop is estimated),
/// "silhouette" when the source is kGroundTruthMask, "depth" and "camera" with normalise_distance_m.
/// When the item has a "silhouette", the IoU of the background-subtraction silhouette against it
/// is recorded (silhouette_iou; NaN otherwise). Throws clothsense::Error naming the item on a
/// missing or unreadable file, and when the folder holds no items.
HangingDataset load_hanging_dataset(const std::string& dir, const HangingViewOptions& options = {},
                                    const core::ProgressFn& progress = {});

/// "background_subtraction" / "ground_truth_mask" and back (throws on an unknown name).
std::string to_string(HangingSilhouetteSource source);
HangingSilhouetteSource hanging_silhouette_source_from_string(const std::string& name);

}  // namespace clothsense::classification

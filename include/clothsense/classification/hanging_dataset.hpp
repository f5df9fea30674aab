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
  kGroundTruthMask,        ///< the dataset's true mask (files role "mask", non-zero = cloth): an upper bound for the features
};

struct HangingViewOptions {
  HangingSilhouetteSource source = HangingSilhouetteSource::kBackgroundSubtraction;
  features::SilhouetteOptions silhouette;
  features::SilhouetteFeatureOptions features;
  std::optional<std::string> validate() const;
};

/// The features of one view from its colour image (CV_8UC3). `background` (CV_8UC3, same size) is
/// the empty scene; when empty, the plain backdrop is estimated from the image border
/// (features::estimate_plain_background). Throws clothsense::Error on bad images or options.
features::SilhouetteFeatures hanging_view_features(const cv::Mat& color, const cv::Mat& background,
                                                   const HangingViewOptions& options = {});

/// Also returns the silhouette it used (for figures).
features::SilhouetteFeatures hanging_view_features(const cv::Mat& color, const cv::Mat& background,
                                                   const HangingViewOptions& options, cv::Mat* silhouette);

/// A dataset of views: labels and features, index-aligned, in index.json order.
struct HangingDataset {
  std::vector<HangingViewLabel> labels;
  std::vector<features::SilhouetteFeatures> features;
  std::vector<std::string> color_files;       ///< the colour image of each view
  std::vector<std::string> background_files;  ///< its background image ("" = none: plain backdrop estimated)
  std::size_t size() const { return labels.size(); }
};

/// Reads DIR/index.json (core::read_dataset_index) and computes every item's features. Each item
/// needs files "color"; "background" is used when present (else the plain backdrop is estimated),
/// and "mask" when the source is kGroundTruthMask. Throws clothsense::Error naming the item on a
/// missing or unreadable file, and when the folder holds no items.
HangingDataset load_hanging_dataset(const std::string& dir, const HangingViewOptions& options = {},
                                    const core::ProgressFn& progress = {});

/// "background_subtraction" / "ground_truth_mask" and back (throws on an unknown name).
std::string to_string(HangingSilhouetteSource source);
HangingSilhouetteSource hanging_silhouette_source_from_string(const std::string& name);

}  // namespace clothsense::classification

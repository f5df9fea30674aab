#include "clothsense/classification/hanging_dataset.hpp"

#include <opencv2/imgcodecs.hpp>

#include "clothsense/core/dataset_index.hpp"
#include "clothsense/core/error.hpp"

namespace clothsense::classification {

std::optional<std::string> HangingViewOptions::validate() const {
  if (auto e = silhouette.validate()) return "silhouette: " + *e;
  if (auto e = features.validate()) return "features: " + *e;
  return std::nullopt;
}

features::SilhouetteFeatures hanging_view_features(const cv::Mat& color, const cv::Mat& background,
                                                   const HangingViewOptions& options, cv::Mat* silhouette) {
  if (auto e = options.validate()) throw Error("hanging view options", *e);
  // [Diss §3.3.1] "These two views are subtracted from a background image to obtain two binary
  // silhouettes of the clothing."
  const cv::Mat bg = background.empty() ? features::estimate_plain_background(color, options.silhouette) : background;
  const cv::Mat s = features::subtract_background(color, bg, options.silhouette);
  if (silhouette) *silhouette = s;
  return features::silhouette_features(color, s, options.features);
}

features::SilhouetteFeatures hanging_view_features(const cv::Mat& color, const cv::Mat& background,
                                                   const HangingViewOptions& options) {
  return hanging_view_features(color, background, options, nullptr);
}

namespace {
cv::Mat read_image(const std::string& path, int flags, const std::string& where) {
  cv::Mat m = cv::imread(path, flags);
  if (m.empty()) throw Error(where, "cannot read image " + path);
  return m;
}
}  // namespace

HangingDataset load_hanging_dataset(const std::string& dir, const HangingViewOptions& options,
                                    const core::ProgressFn& progress) {
  if (auto e = options.validate()) throw Error("hanging view options", *e);
  const core::DatasetIndex index = core::read_dataset_index(dir);
  if (index.items.empty()) throw Error(dir, "dataset has no items");
  HangingDataset data;
  for (std::size_t i = 0; i < index.items.size(); ++i) {
    core::report(progress, "hanging features", i, index.items.size());
    const core::DatasetItem& item = index.items[i];
    const std::string where = dir + " item " + item.id;
    const cv::Mat color = read_image(item.file("color"), cv::IMREAD_COLOR, where);
    features::SilhouetteFeatures f;
    if (options.source == HangingSilhouetteSource::kGroundTruthMask) {
      const cv::Mat mask = read_image(item.file("mask"), cv::IMREAD_GRAYSCALE, where);
      f = features::silhouette_features(color, mask, options.features);
    } else {
      cv::Mat background;
      if (item.files.count("background")) background = read_image(item.file("background"), cv::IMREAD_COLOR, where);
      try {
        f = hanging_view_features(color, background, options);
      } catch (const Error& e) {
        throw Error(where, e.what());
      }
    }
    data.labels.push_back({item.id, item.article, item.category});
    data.features.push_back(std::move(f));
    data.color_files.push_back(item.file("color"));
    data.background_files.push_back(item.files.count("background") ? item.file("background") : std::string());
  }
  core::report(progress, "hanging features", index.items.size(), index.items.size());
  return data;
}

std::string to_string(HangingSilhouetteSource source) {
  return source == HangingSilhouetteSource::kGroundTruthMask ? "ground_truth_mask" : "background_subtraction";
}

HangingSilhouetteSource hanging_silhouette_source_from_string(const std::string& name) {
  if (name == "background_subtraction") return HangingSilhouetteSource::kBackgroundSubtraction;
  if (name == "ground_truth_mask") return HangingSilhouetteSource::kGroundTruthMask;
  throw Error("silhouette source \"" + name + "\"", "unknown; use background_subtraction or ground_truth_mask");
}

}  // namespace clothsense::classification

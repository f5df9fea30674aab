#include "clothsense/classification/hanging_dataset.hpp"

#include <algorithm>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/dataset_index.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/image_file.hpp"
#include "clothsense/core/frame_io.hpp"

namespace clothsense::classification {

std::optional<std::string> HangingViewOptions::validate() const {
  if (auto e = silhouette.validate()) return "silhouette: " + *e;
  if (auto e = features.validate()) return "features: " + *e;
  if (!(normalise_distance_m >= 0)) return "normalise_distance_m must be >= 0";
  return std::nullopt;
}

namespace {

// The view as seen from `distance_m`: scale k = z / distance_m about the principal point, z the
// median depth over the silhouette (pinhole: image size of an object ∝ 1 / z).
void normalise_distance(cv::Mat& color, cv::Mat& silhouette, const HangingViewImages& view, double distance_m) {
  if (view.depth_m.empty() || view.depth_m.type() != CV_32FC1 || view.depth_m.size() != color.size())
    throw Error("hanging view", "normalise_distance_m needs a CV_32F depth image of the colour image's size");
  if (!(view.fx > 0)) throw Error("hanging view", "normalise_distance_m needs the camera's focal length");
  std::vector<float> z;
  for (int y = 0; y < silhouette.rows; ++y)
    for (int x = 0; x < silhouette.cols; ++x)
      if (silhouette.at<std::uint8_t>(y, x) && view.depth_m.at<float>(y, x) > 0) z.push_back(view.depth_m.at<float>(y, x));
  if (z.empty()) return;  // no depth on the garment: leave the view as it is
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
  const double k = z[z.size() / 2] / distance_m;
  const cv::Matx23d M(k, 0, (1 - k) * view.cx, 0, k, (1 - k) * view.cy);  // p' = c + k (p - c)
  cv::warpAffine(color, color, M, color.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::warpAffine(silhouette, silhouette, M, silhouette.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
}

}  // namespace

features::SilhouetteFeatures hanging_view_features(const HangingViewImages& view, const HangingViewOptions& options,
                                                   cv::Mat* silhouette) {
  if (auto e = options.validate()) throw Error("hanging view options", *e);
  // [Diss §3.3.1] "These two views are subtracted from a background image to obtain two binary
  // silhouettes of the clothing."
  const cv::Mat bg =
      view.background.empty() ? features::estimate_plain_background(view.color, options.silhouette) : view.background;
  cv::Mat s = features::subtract_background(view.color, bg, options.silhouette);
  cv::Mat color = view.color;
  if (options.normalise_distance_m > 0) {
    color = view.color.clone();
    normalise_distance(color, s, view, options.normalise_distance_m);
  }
  if (silhouette) *silhouette = s;
  return features::silhouette_features(color, s, options.features);
}

features::SilhouetteFeatures hanging_view_features(const cv::Mat& color, const cv::Mat& background,
                                                   const HangingViewOptions& options) {
  HangingViewImages v;
  v.color = color;
  v.background = background;
  return hanging_view_features(v, options);
}

namespace {
cv::Mat read_image(const std::string& path, int flags, const std::string& where) {
  try {
    cv::Mat image = core::read_image_file(path, flags);
    core::check_sensor_image_size(image, path);
    return image;
  } catch (const Error& e) {
    throw Error(where, e.what());
  }
}
}  // namespace

HangingDataset load_hanging_dataset(const std::string& dir, const HangingViewOptions& options,
                                    const core::ProgressFn& progress) {
  if (auto e = options.validate()) throw Error("hanging view options", *e);
  const core::DatasetIndex index = core::read_dataset_index(dir);
  core::check_dataset_kind(index, dir, "hanging");
  if (index.items.empty()) throw Error(dir, "dataset has no items");
  HangingDataset data;
  for (std::size_t i = 0; i < index.items.size(); ++i) {
    core::report(progress, "hanging features", i, index.items.size());
    const core::DatasetItem& item = index.items[i];
    const std::string where = dir + " item " + item.id;
    const cv::Mat color = read_image(item.file("color"), cv::IMREAD_COLOR, where);
    features::SilhouetteFeatures f;
    cv::Mat truth, used;
    if (item.files.count("silhouette")) truth = read_image(item.file("silhouette"), cv::IMREAD_GRAYSCALE, where);
    try {
      HangingViewImages view;
      view.color = color;
      if (item.files.count("background")) view.background = read_image(item.file("background"), cv::IMREAD_COLOR, where);
      if (options.normalise_distance_m > 0) {
        const core::CameraInfo cam = core::read_camera_json(item.file("camera"));
        view.depth_m = core::read_depth_png(item.file("depth"), cam.depth_scale);
        view.fx = cam.camera.fx, view.cx = cam.camera.cx, view.cy = cam.camera.cy;
      }
      if (options.source == HangingSilhouetteSource::kGroundTruthMask) {
        if (truth.empty()) throw Error("no \"silhouette\" file for the ground-truth source");
        used = truth;
        if (options.normalise_distance_m > 0) {
          cv::Mat c = color.clone();
          normalise_distance(c, used, view, options.normalise_distance_m);
          f = features::silhouette_features(c, used, options.features);
        } else {
          f = features::silhouette_features(color, used, options.features);
        }
        truth = cv::Mat();  // IoU against itself says nothing
      } else {
        HangingViewOptions native = options;  // IoU is measured before any rescaling
        native.normalise_distance_m = 0;
        f = hanging_view_features(view, options);
        if (!truth.empty()) hanging_view_features(view, native, &used);
      }
    } catch (const Error& e) {
      throw Error(where, e.what());
    }
    double iou = std::numeric_limits<double>::quiet_NaN();
    if (!truth.empty() && truth.size() == used.size()) {
      const int inter = cv::countNonZero((truth != 0) & (used != 0));
      const int uni = cv::countNonZero((truth != 0) | (used != 0));
      iou = uni > 0 ? static_cast<double>(inter) / uni : 1.0;
    }
    data.silhouette_iou.push_back(iou);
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

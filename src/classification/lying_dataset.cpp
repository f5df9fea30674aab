#include "clothsense/classification/lying_dataset.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <map>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/image_file.hpp"
#include "clothsense/core/frame_io.hpp"

namespace clothsense::classification {

std::vector<LyingArticle> group_lying_articles(const core::DatasetIndex& index) {
  std::map<int, LyingArticle> by_id;
  for (std::size_t i = 0; i < index.items.size(); ++i) {
    const core::DatasetItem& item = index.items[i];
    if (item.article < 0) continue;
    const auto cat = core::category_from_name(item.category);
    if (!cat) throw Error("item '" + item.id + "'", "unknown category '" + item.category + "'");
    const auto lying = core::lying_category(*cat);
    if (!lying) continue;  // underwear: not one of [Diss]'s seven lying categories
    auto [it, inserted] = by_id.emplace(item.article, LyingArticle{item.article, *lying, item.characteristics, {}});
    LyingArticle& a = it->second;
    if (!inserted && (a.category != *lying || a.characteristics != item.characteristics))
      throw Error("item '" + item.id + "'", "disagrees with item '" + index.items[static_cast<std::size_t>(a.items[0])].id +
                                                "' of article " + std::to_string(item.article) +
                                                " on category or characteristics");
    a.items.push_back(static_cast<int>(i));
  }
  std::vector<LyingArticle> out;
  for (auto& [id, a] : by_id) out.push_back(std::move(a));
  return out;
}

cv::Mat article_mask(const cv::Mat& ids, int garment_id) {
  if (ids.empty() || ids.type() != CV_8UC1) throw Error("article_mask", "need an 8-bit single-channel mask");
  if (garment_id >= 0) return ids == garment_id;
  // docs/formats.md, "Simulated datasets": 1..249 = garments, 250 = table, 251 = background, 255 = skin.
  const cv::Mat garments = (ids >= 1) & (ids <= 249);
  if (cv::countNonZero(garments) > 0) return garments;
  return ids != 0;
}

cv::Mat read_article_mask(const std::string& path, const cv::Size& frame_size, int garment_id) {
  const cv::Mat ids = core::read_image_file(path, cv::IMREAD_UNCHANGED);
  if (ids.type() != CV_8UC1) throw Error(path, "not an 8-bit single-channel mask");
  if (ids.size() != frame_size)
    throw Error(path, "mask is " + std::to_string(ids.cols) + "x" + std::to_string(ids.rows) + ", the frame " +
                          std::to_string(frame_size.width) + "x" + std::to_string(frame_size.height));
  cv::Mat mask = article_mask(ids, garment_id);
  if (cv::countNonZero(mask) == 0) throw Error(path, "the mask holds no article pixel");
  return mask;
}

LyingInstance read_lying_instance(const core::DatasetItem& item) {
  const std::string where = "item '" + item.id + "'";
  try {
    const core::CameraInfo cam = core::read_camera_json(item.file("camera"));
    LyingInstance inst;
    inst.frame = core::read_frame_pair(item.file("color"), item.file("depth"), cam.camera, cam.depth_scale);
    int garment_id = -1;
    if (item.files.count("labels")) {
      const nlohmann::json labels = nlohmann::json::parse(core::read_text_file(item.file("labels")), nullptr, false);
      if (labels.is_object() && labels.contains("garment_mask_id") && labels["garment_mask_id"].is_number_integer())
        garment_id = labels["garment_mask_id"].get<int>();
    }
    inst.mask = read_article_mask(item.file("mask"), inst.frame.color.size(), garment_id);
    return inst;
  } catch (const Error& e) {
    throw Error(where, e.what());
  }
}

std::vector<features::InstanceFeatures> lying_instance_features(const core::DatasetIndex& index,
                                                                const std::vector<int>& items,
                                                                const features::InstanceFeatureOptions& options,
                                                                const std::string& cache_dir,
                                                                const core::ProgressFn& progress,
                                                                core::TaskPool* pool) {
  if (!cache_dir.empty()) core::ensure_directory(cache_dir);
  for (const int i : items)
    if (i < 0 || static_cast<std::size_t>(i) >= index.items.size())
      throw Error("lying_instance_features", "item index " + std::to_string(i) + " out of range");
  std::vector<features::InstanceFeatures> out(items.size());
  core::report(progress, "instance features", 0, items.size());
  core::parallel_for(
      pool, items.size(),
      [&](std::size_t k) {
        const core::DatasetItem& item = index.items[static_cast<std::size_t>(items[k])];
        const std::string cached =
            cache_dir.empty() ? std::string() : (std::filesystem::path(cache_dir) / (item.id + ".features.bin")).string();
        if (!cached.empty() && std::filesystem::exists(cached)) {
          out[k] = features::load_instance_features(cached);
          return;
        }
        const LyingInstance inst = read_lying_instance(item);
        out[k] = features::compute_instance_features(inst.frame, inst.mask, options);
        if (!cached.empty()) features::save_instance_features(out[k], cached);
      },
      [&](std::size_t done) { core::report(progress, "instance features", done, items.size()); });
  return out;
}

}  // namespace clothsense::classification

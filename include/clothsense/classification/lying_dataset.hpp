#pragma once
/// \file lying_dataset.hpp
/// A labelled lying dataset (core/dataset_index.hpp, kind "lying": overhead RGB-D frame + mask per
/// instance) as articles of [Diss]'s seven lying categories, and the low-level instance features
/// of its items (features/low_level.hpp), cached on disk.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "clothsense/core/clothing.hpp"
#include "clothsense/core/dataset_index.hpp"
#include "clothsense/core/progress.hpp"
#include "clothsense/core/rgbd_frame.hpp"
#include "clothsense/core/task_pool.hpp"
#include "clothsense/features/low_level.hpp"

namespace clothsense::classification {

struct LyingArticle {
  int article = -1;         ///< article id in the dataset
  std::string category;     ///< lying category name (core::lying_categories(): shirt, cloth, ...)
  core::Characteristics characteristics;
  std::vector<int> items;   ///< indices into DatasetIndex::items: the article's instances, in index order
};

/// Groups the index's items by article. Both shirt kinds count as "shirt" [Diss §3.3.2.2]; items
/// of a category without a lying category (underwear) or without an article id are left out.
/// Articles are ordered by id. Throws clothsense::Error naming the items when two instances of one
/// article disagree on category or characteristics.
std::vector<LyingArticle> group_lying_articles(const core::DatasetIndex& index);

struct LyingInstance {
  core::RgbdFrame frame;
  cv::Mat mask;  ///< CV_8U, 255 = the article
};

/// The article in an instance-id mask (CV_8U): pixels == `garment_id` when it is >= 0; else the
/// garment ids 1..249 of the simulated datasets (docs/formats.md) when any pixel has one; else
/// every non-zero pixel. Returns 255 = article.
cv::Mat article_mask(const cv::Mat& ids, int garment_id = -1);
/// article_mask of the mask file at `path`, checked: an 8-bit single-channel image of `frame_size` with at least
/// one article pixel; throws clothsense::Error naming the file otherwise (an empty mask has no features to classify).
cv::Mat read_article_mask(const std::string& path, const cv::Size& frame_size, int garment_id = -1);

/// Reads an item's colour, depth and camera files and its article mask: the item's "mask" file
/// (instance ids) through article_mask, with the "garment_mask_id" of the item's labels.json when it
/// has a "labels" file with that field. Throws clothsense::Error naming the item on a missing or
/// unreadable file.
LyingInstance read_lying_instance(const core::DatasetItem& item);

/// Low-level instance features (features::compute_instance_features) of the items `items` of
/// `index`, in that order. With a non-empty `cache_dir`, each is stored as
/// cache_dir/<item id>.features.bin and read from there on a later call (the caller keeps one cache
/// folder per feature options). With a pool, the items are computed in parallel on its threads (same results).
std::vector<features::InstanceFeatures> lying_instance_features(const core::DatasetIndex& index,
                                                                const std::vector<int>& items,
                                                                const features::InstanceFeatureOptions& options,
                                                                const std::string& cache_dir,
                                                                const core::ProgressFn& progress = {},
                                                                core::TaskPool* pool = nullptr);

}  // namespace clothsense::classification

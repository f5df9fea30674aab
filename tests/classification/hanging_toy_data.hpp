#pragma once
// A toy hanging dataset with well-separated silhouettes: three shapes (disc, tall bar, wide ellipse)
// whose areas, eccentricities and outlines differ far more than one article's views do.

#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "clothsense/classification/hanging_dataset.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::classification::test {

inline const std::vector<std::string>& toy_categories() {
  static const std::vector<std::string> k = {"short_sleeve_shirt", "pants", "socks"};
  return k;
}

/// Colour image of view `view` of article `article` (category = article % 3) on a plain backdrop.
/// `jitter` scales the per-view shift [px] and size change [fraction]; 0 = all views identical.
inline cv::Mat toy_image(int article, int view, double jitter, std::uint64_t seed) {
  core::Rng rng(core::derive_seed(seed, static_cast<std::uint64_t>(article * 100 + view)));
  const int category = article % 3;
  const double s = (1.0 + 0.04 * (article / 3)) * (1.0 + jitter * rng.uniform(-0.03, 0.03));  // articles of a category differ in size
  const cv::Point c(100 + static_cast<int>(jitter * rng.uniform(-3, 3)), 110 + static_cast<int>(jitter * rng.uniform(-3, 3)));
  cv::Mat img(220, 200, CV_8UC3, cv::Scalar(210, 205, 200));
  const cv::Scalar cloth(40 + 10 * article, 80, 160);
  if (category == 0) cv::circle(img, c, static_cast<int>(25 * s), cloth, cv::FILLED);
  if (category == 1) cv::rectangle(img, cv::Rect(c.x - static_cast<int>(15 * s), c.y - static_cast<int>(75 * s),
                                               static_cast<int>(30 * s), static_cast<int>(150 * s)), cloth, cv::FILLED);
  if (category == 2) cv::ellipse(img, c, cv::Size(static_cast<int>(80 * s), static_cast<int>(45 * s)), 0, 0, 360, cloth, cv::FILLED);
  return img;
}

/// `articles` articles (category = article % 3) × `views` views; ids "a<article>_v<view>".
inline HangingDataset toy_dataset(int articles, int views, double jitter, std::uint64_t seed) {
  HangingDataset d;
  for (int a = 0; a < articles; ++a)
    for (int v = 0; v < views; ++v) {
      d.labels.push_back({"a" + std::to_string(a) + "_v" + std::to_string(v), a, toy_categories()[static_cast<std::size_t>(a % 3)]});
      d.features.push_back(hanging_view_features(toy_image(a, v, jitter, seed), cv::Mat()));
      d.color_files.emplace_back();
      d.background_files.emplace_back();
    }
  return d;
}

}  // namespace clothsense::classification::test

#pragma once
/// \file toy_lying_dataset.hpp
/// A small labelled lying dataset written to disk in the simulated datasets' layout, from the
/// constructed frames of lying_scene.hpp, for tests of the lying classifier and its CLI.

#include <filesystem>
#include <string>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/dataset_index.hpp"
#include "clothsense/core/frame_io.hpp"
#include "support/lying_scene.hpp"

namespace clothsense::test {

/// A lying dataset on disk: `per` articles each of socks (small ellipses) and cloths (large
/// ones), two instances each, written in the world's layout (frame + mask with the article at
/// id 1 and the table at 250, labels.json naming garment_mask_id 1, index.json).
inline core::DatasetIndex write_toy_lying_dataset(const std::filesystem::path& dir, int per, std::uint64_t seed) {
  core::DatasetIndex index;
  index.kind = "lying";
  index.seed = seed;
  int article = 0;
  for (const char* cat : {"socks", "cloth"}) {
    for (int a = 0; a < per; ++a, ++article) {
      core::Characteristics c;
      core::set(c, std::string(cat) == "socks" ? core::Characteristic::kElasticBand : core::Characteristic::kPlaid);
      for (int i = 0; i < 2; ++i) {
        const std::string id = "a" + std::to_string(article) + "_i" + std::to_string(i);
        const auto sub = dir / id;
        std::filesystem::create_directories(sub);
        const cv::Size2d axes = std::string(cat) == "socks" ? cv::Size2d(50, 22) : cv::Size2d(120, 100);
        const test::LyingScene s = make_lying_scene(core::derive_seed(seed, static_cast<std::uint64_t>(article * 2 + i)),
                                                          axes, 30.0 * i + 10.0 * a);
        core::write_frame(sub.string(), 0, s.frame);
        cv::Mat ids(s.mask.size(), CV_8U, cv::Scalar(250));
        ids.setTo(1, s.mask);
        core::write_image((sub / "000000.mask.png").string(), ids);
        core::write_text_file((sub / "labels.json").string(), "{\"garment_mask_id\": 1}");
        core::DatasetItem item;
        item.id = id;
        item.article = article;
        item.category = cat;
        item.characteristics = c;
        item.instance = i;
        item.files = {{"color", id + "/000000.color.png"}, {"depth", id + "/000000.depth.png"},
                      {"mask", id + "/000000.mask.png"},   {"camera", id + "/camera.json"},
                      {"labels", id + "/labels.json"}};
        index.items.push_back(item);
      }
    }
  }
  core::write_dataset_index(dir.string(), index);
  return core::read_dataset_index(dir.string());
}

}  // namespace clothsense::test

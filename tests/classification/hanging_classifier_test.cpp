#include "clothsense/classification/hanging_classifier.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/dataset_index.hpp"
#include "clothsense/core/error.hpp"
#include "hanging_toy_data.hpp"
#include "support/test_paths.hpp"

namespace clothsense::classification {
namespace {

constexpr double kScoreTol = 1e-9;  // both sides sum the same exact distances

// The pruned 1-NN of the model finds the same minimum as scoring every reference.
TEST(HangingClassifier, PrunedNearestEqualsExhaustiveSeed6) {
  const HangingDataset refs = test::toy_dataset(6, 3, 1.0, 6);
  for (const HangingTest& t : hanging_tests()) {
    HangingClassifierOptions o;
    o.test = t.key();
    const HangingClassifier model(refs, o);
    for (int k = 0; k < 6; ++k) {
      const features::SilhouetteFeatures q = hanging_view_features(test::toy_image(k, 7, 2.0, 99), cv::Mat());
      const HangingImagePrediction p = model.predict_image(q);
      double best = 1e300;
      for (const auto& f : refs.features)
        best = std::min(best, hanging_match_score(hanging_feature_distances(q, f), t.weights, model.normalisers()));
      EXPECT_NEAR(p.score, best, kScoreTol) << t.name << " query " << k;
      EXPECT_EQ(p.category, test::toy_categories()[static_cast<std::size_t>(k % 3)]) << t.name;
      EXPECT_NEAR(p.category_scores.at(p.category), p.score, kScoreTol);
    }
  }
}

TEST(HangingClassifier, ArticlePredictionAndSaveLoadRoundTripSeed12) {
  const HangingDataset refs = test::toy_dataset(6, 3, 1.0, 12);
  HangingClassifierOptions o;
  o.test = "combo_b";
  const HangingClassifier model(refs, o);
  const auto dir = clothsense::test::fresh_temp_dir("model");
  const std::string path = (dir / "hanging.model").string();
  model.save(path);
  const HangingClassifier back = HangingClassifier::load(path);
  EXPECT_EQ(back.normalisers(), model.normalisers());
  EXPECT_EQ(back.weights(), model.weights());
  ASSERT_EQ(back.references().size(), refs.size());
  for (std::size_t i = 0; i < refs.size(); ++i) {
    EXPECT_EQ(back.references().labels[i].id, refs.labels[i].id);
    EXPECT_EQ(back.references().features[i].silhouette_edges, refs.features[i].silhouette_edges);
    EXPECT_EQ(back.references().features[i].gray_edges, refs.features[i].gray_edges);
  }
  std::vector<features::SilhouetteFeatures> views;
  for (int v = 0; v < 4; ++v) views.push_back(back.view_features(test::toy_image(4, 20 + v, 1.0, 77)));
  const HangingArticlePrediction a = back.predict_article(views);
  EXPECT_EQ(a.category, test::toy_categories()[1]);
  EXPECT_EQ(a.category_distances.size(), 3u);
  const HangingArticlePrediction a0 = model.predict_article(views);
  EXPECT_EQ(a0.article, a.article);
  EXPECT_DOUBLE_EQ(a0.distance, a.distance);

  core::write_text_file((dir / "bad.model").string(), "not a model");
  EXPECT_THROW(HangingClassifier::load((dir / "bad.model").string()), Error);
  EXPECT_THROW(HangingClassifier::load((dir / "missing.model").string()), Error);
  EXPECT_THROW(model.predict_image(hanging_view_features(cv::Mat(50, 50, CV_8UC3, cv::Scalar::all(9)), cv::Mat())), Error);
}

TEST(HangingDataset, LoadsIndexAndUsesBackgroundSeed3) {
  const auto dir = clothsense::test::fresh_temp_dir("ds");
  core::DatasetIndex idx;
  idx.kind = "hanging";
  for (int a = 0; a < 3; ++a) {
    core::DatasetItem item;
    item.id = "a" + std::to_string(a);
    item.article = a;
    item.category = test::toy_categories()[static_cast<std::size_t>(a)];
    const std::string color = (dir / (item.id + ".color.png")).string();
    cv::imwrite(color, test::toy_image(a, 0, 1.0, 3));
    item.files["color"] = color;
    idx.items.push_back(item);
  }
  core::write_dataset_index(dir.string(), idx);
  const HangingDataset d = load_hanging_dataset(dir.string());
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d.labels[1].category, "pants");
  EXPECT_NEAR(d.features[1].area_px, 30 * 150, 0.1 * 30 * 150);
  HangingViewOptions gt;
  gt.source = HangingSilhouetteSource::kGroundTruthMask;
  EXPECT_THROW(load_hanging_dataset(dir.string(), gt), Error);  // no "mask" files
}

// get<int>() of a float beyond int's range is undefined behaviour; the loader names the field instead.
TEST(HangingClassifier, IntegerFieldOutsideTheIntRangeIsAnErrorSeed12) {
  const auto dir = clothsense::test::fresh_temp_dir("model_int");
  const std::string path = (dir / "hanging.model").string();
  HangingClassifier(test::toy_dataset(3, 1, 1.0, 12), HangingClassifierOptions{}).save(path);
  const std::string bytes = core::read_text_file(path);
  const nlohmann::json good = nlohmann::json::from_cbor(bytes.begin(), bytes.end());
  for (const char* field : {"image_size", "aperture", "format_version"}) {
    nlohmann::json j = good;
    if (std::string(field) == "image_size") j["image_size"][0] = 1e300;
    if (std::string(field) == "aperture") j["view_options"]["features"]["gray_canny"]["aperture"] = -3e9;
    if (std::string(field) == "format_version") j["format_version"] = 4294967297.0;
    const std::vector<std::uint8_t> cbor = nlohmann::json::to_cbor(j);
    core::write_text_file(path, std::string(cbor.begin(), cbor.end()));
    try {
      HangingClassifier::load(path);
      ADD_FAILURE() << field;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("must be an integer"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace clothsense::classification

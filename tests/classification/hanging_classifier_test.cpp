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

// The learned method (test shape_svm): right on well-separated toy shapes, probabilities that sum to one,
// a saved model that predicts exactly what the trained one does, bad input named.
TEST(HangingClassifier, ShapeSvmClassifiesAndRoundTripsSeed21) {
  const HangingDataset refs = test::toy_dataset(6, 4, 1.0, 21);
  HangingClassifierOptions o;
  o.test = kHangingShapeSvm;
  const HangingClassifier model(refs, o);
  const auto dir = clothsense::test::fresh_temp_dir("shape_model");
  const std::string path = (dir / "hanging.model").string();
  model.save(path);
  const HangingClassifier back = HangingClassifier::load(path);
  EXPECT_EQ(back.options().test, kHangingShapeSvm);
  constexpr double kSumTol = 1e-12;  // renormalised to one
  for (int k = 0; k < 6; ++k) {
    const features::SilhouetteFeatures q = hanging_view_features(test::toy_image(k, 9, 2.0, 99), cv::Mat());
    const auto p = model.category_probabilities(q);
    ASSERT_EQ(p.size(), 3u);
    double sum = 0;
    for (const auto& [c, v] : p) sum += v;
    EXPECT_NEAR(sum, 1.0, kSumTol);
    const HangingImagePrediction ip = model.predict_image(q);
    EXPECT_EQ(ip.category, test::toy_categories()[static_cast<std::size_t>(k % 3)]) << "query " << k;
    EXPECT_EQ(back.category_probabilities(q), p) << "query " << k;  // same numbers after the round trip
    EXPECT_EQ(back.predict_image(q).category, ip.category);
  }
  std::vector<features::SilhouetteFeatures> views;
  for (int v = 0; v < 3; ++v) views.push_back(back.view_features(test::toy_image(2, 30 + v, 1.0, 5)));
  const HangingArticlePrediction a = back.predict_article(views);
  EXPECT_EQ(a.category, test::toy_categories()[2]);
  EXPECT_DOUBLE_EQ(a.distance, model.predict_article(views).distance);

  // A 1-NN test gives no probabilities; invalid options and a model without its SVMs are named.
  HangingClassifierOptions nn;
  nn.test = "binary_edges";
  EXPECT_THROW(HangingClassifier(refs, nn).category_probabilities(views.front()), Error);
  HangingClassifierOptions bad = o;
  bad.shape.C = 0;
  EXPECT_TRUE(bad.validate().has_value());
  EXPECT_THROW(HangingClassifier(refs, bad), Error);
  const std::string bytes = core::read_text_file(path);
  nlohmann::json j = nlohmann::json::from_cbor(bytes.begin(), bytes.end());
  EXPECT_EQ(j.at("format_version").get<int>(), HangingClassifier::kFormatVersion);
  j.erase("shape_model");
  const std::vector<std::uint8_t> cbor = nlohmann::json::to_cbor(j);
  core::write_text_file(path, std::string(cbor.begin(), cbor.end()));
  try {
    HangingClassifier::load(path);
    ADD_FAILURE() << "a shape_svm model without shape_model loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("shape_model"), std::string::npos) << e.what();
  }
}

// Files written before the learned method (format_version 1, no shape fields) still load.
TEST(HangingClassifier, FormatVersionOneStillLoadsSeed12) {
  HangingClassifierOptions o;
  o.test = "combo_a";
  const HangingClassifier model(test::toy_dataset(6, 2, 1.0, 12), o);
  const auto dir = clothsense::test::fresh_temp_dir("model_v1");
  const std::string path = (dir / "hanging.model").string();
  model.save(path);
  const std::string bytes = core::read_text_file(path);
  nlohmann::json j = nlohmann::json::from_cbor(bytes.begin(), bytes.end());
  j["format_version"] = 1;
  std::vector<std::uint8_t> cbor = nlohmann::json::to_cbor(j);
  core::write_text_file(path, std::string(cbor.begin(), cbor.end()));
  const HangingClassifier back = HangingClassifier::load(path);
  EXPECT_EQ(back.normalisers(), model.normalisers());
  j["format_version"] = 3;
  cbor = nlohmann::json::to_cbor(j);
  core::write_text_file(path, std::string(cbor.begin(), cbor.end()));
  EXPECT_THROW(HangingClassifier::load(path), Error);
}

// With the Binary Edges term on, each category's score is -log max(P, floor) + min Φ_BE / T, Φ_BE as the
// Binary Edges 1-NN model of the same references computes it.
TEST(HangingClassifier, ShapeSvmScoreAddsTheBinaryEdgesTermSeed23) {
  const HangingDataset refs = test::toy_dataset(6, 3, 1.0, 23);
  HangingClassifierOptions o;
  o.test = kHangingShapeSvm;
  o.shape.binary_edges_temperature = 0.05;
  const HangingClassifier shape(refs, o);
  HangingClassifierOptions be;
  be.test = "binary_edges";
  const HangingClassifier nn(refs, be);
  EXPECT_EQ(shape.normalisers(), nn.normalisers());
  constexpr double kTol = 1e-9;  // the same exact distances, one division apart
  for (int k = 0; k < 3; ++k) {
    const features::SilhouetteFeatures q = hanging_view_features(test::toy_image(k, 8, 2.0, 31), cv::Mat());
    const auto p = shape.category_probabilities(q);
    const HangingImagePrediction a = shape.predict_image(q), b = nn.predict_image(q);
    for (const auto& [c, prob] : p)
      EXPECT_NEAR(a.category_scores.at(c),
                  -std::log(std::max(prob, o.shape.probability_floor)) + b.category_scores.at(c) / 0.05, kTol)
          << c;
  }
}

}  // namespace
}  // namespace clothsense::classification

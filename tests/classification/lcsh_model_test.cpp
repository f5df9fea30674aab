#include "clothsense/classification/lcsh_model.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "support/test_paths.hpp"

namespace clothsense::classification {
namespace {

/// Articles of three categories as 534-d vectors: category w has value 1 on the dimensions
/// d with d % 3 == w (else 0), plus N(0, 0.1) noise. Characteristic k is present in category
/// k % 3, so every level is separable.
struct Toy {
  Eigen::MatrixXd X;
  std::vector<int> labels;
  std::vector<core::Characteristics> chars;
};
Toy make_toy(std::uint64_t seed, int per) {
  core::Rng rng(seed);
  Toy t;
  t.X.resize(3 * per, features::kLowLevelSize);
  for (int i = 0; i < 3 * per; ++i) {
    const int w = i % 3;
    t.labels.push_back(w);
    for (int d = 0; d < features::kLowLevelSize; ++d) t.X(i, d) = (d % 3 == w ? 1.0 : 0.0) + rng.normal(0, 0.1);
    core::Characteristics c;
    for (int k = 0; k < core::kCharacteristicCount; ++k) c.set(static_cast<std::size_t>(k), k % 3 == w);
    t.chars.push_back(c);
  }
  return t;
}

LcshOptions fast_options(features::FeatureSet set) {
  LcshOptions o;
  o.feature_set = set;
  o.characteristic_svm.probability_folds = 3;
  return o;
}

TEST(LcshModel, Seed41EveryMethodIsPerfectOnASeparableToyProblem) {
  const Toy train = make_toy(41, 8), test = make_toy(42, 8);
  for (features::FeatureSet set :
       {features::FeatureSet::kLocal, features::FeatureSet::kGlobal, features::FeatureSet::kLocalAndGlobal}) {
    const LcshModel m = LcshModel::train({"a", "b", "c"}, train.X, train.labels, train.chars, fast_options(set));
    EXPECT_EQ(m.training_articles(), 24);
    for (int i = 0; i < test.X.rows(); ++i) {
      const LcshPrediction p = m.predict(test.X.row(i).transpose());
      const int t = test.labels[static_cast<std::size_t>(i)];
      EXPECT_EQ(p.category, t) << features::feature_set_name(set) << " article " << i;
      EXPECT_EQ(p.category_lch, t);
      EXPECT_EQ(p.category_baseline, t);
      EXPECT_EQ(p.characteristics.present, test.chars[static_cast<std::size_t>(i)]);
    }
  }
}

TEST(LcshModel, Seed43SaveLoadRoundTripPredictsIdentically) {
  const Toy train = make_toy(43, 6), test = make_toy(44, 4);
  const LcshModel m =
      LcshModel::train({"a", "b", "c"}, train.X, train.labels, train.chars, fast_options(features::FeatureSet::kGlobal));
  const auto path = (test::fresh_temp_dir("model") / "lying.model.json").string();
  m.save(path);
  const LcshModel back = LcshModel::load(path);
  EXPECT_EQ(back.categories(), m.categories());
  EXPECT_EQ(back.options().feature_set, features::FeatureSet::kGlobal);
  EXPECT_TRUE(back.selection_masks().isApprox(m.selection_masks()));
  EXPECT_FALSE(back.feature_builder().has_value());
  for (int i = 0; i < test.X.rows(); ++i) {
    const LcshPrediction a = m.predict(test.X.row(i).transpose()), b = back.predict(test.X.row(i).transpose());
    EXPECT_EQ(a.category, b.category);
    EXPECT_EQ(a.category_baseline, b.category_baseline);
    for (int k = 0; k < core::kCharacteristicCount; ++k) {
      EXPECT_EQ(a.characteristics.decision(k), b.characteristics.decision(k));
      EXPECT_EQ(a.characteristics.probability(k), b.characteristics.probability(k));
    }
    for (int w = 0; w < 3; ++w) EXPECT_EQ(a.baseline_probability(w), b.baseline_probability(w));
  }
}

TEST(LcshModel, Seed46CrossValidatedSelectionInputKeepsTheToyProblemPerfectAndIsSaved) {
  const Toy train = make_toy(46, 8), test = make_toy(47, 4);
  LcshOptions o = fast_options(features::FeatureSet::kLocal);
  o.selection_input = SelectionInput::kCrossValidatedPredictions;
  o.train_baseline = false;
  const LcshModel m = LcshModel::train({"a", "b", "c"}, train.X, train.labels, train.chars, o);
  EXPECT_FALSE(m.baseline().has_value());
  for (int i = 0; i < test.X.rows(); ++i) {
    const LcshPrediction p = m.predict(test.X.row(i).transpose());
    EXPECT_EQ(p.category, test.labels[static_cast<std::size_t>(i)]);
    EXPECT_EQ(p.category_baseline, -1);
  }
  const auto path = (test::fresh_temp_dir("cv") / "m.json").string();
  m.save(path);
  const LcshModel back = LcshModel::load(path);
  EXPECT_EQ(back.options().selection_input, SelectionInput::kCrossValidatedPredictions);
  EXPECT_FALSE(back.baseline().has_value());
}

TEST(LcshModel, BadInputThrows) {
  const Toy t = make_toy(45, 3);
  EXPECT_THROW(LcshModel::train({"a"}, t.X, t.labels, t.chars, {}), Error);
  EXPECT_THROW(LcshModel::train({"a", "b"}, t.X, t.labels, t.chars, {}), Error);  // label 2 out of range
  EXPECT_THROW(LcshModel::train({"a", "b", "c"}, t.X.leftCols(100), t.labels, t.chars, {}), Error);
  const auto dir = test::fresh_temp_dir("bad");
  core::write_text_file((dir / "x.json").string(), "{\"format\": \"clothsense.lying_model\", \"format_version\": 99}");
  EXPECT_THROW(LcshModel::load((dir / "x.json").string()), Error);
  EXPECT_THROW(LcshModel::load((dir / "missing.json").string()), Error);
}

// Model files that made LcshModel::load throw a json exception, cast 1e300 to int or trip an Eigen assertion
// (found with fuzz/lying_model_fuzz.cpp's target, docs/reliability.md): each is a clothsense::Error naming the file.
TEST(LcshModel, Seed43MalformedModelFilesAreErrorsNamingTheFile) {
  const Toy train = make_toy(43, 4);
  const auto dir = test::fresh_temp_dir("bad_model");
  const std::string path = (dir / "lying.model.json").string();
  LcshModel::train({"a", "b", "c"}, train.X, train.labels, train.chars, fast_options(features::FeatureSet::kGlobal))
      .save(path);
  const nlohmann::json good = nlohmann::json::parse(core::read_text_file(path));
  auto expect_error = [&](const std::function<void(nlohmann::json&)>& edit, const std::string& fragment) {
    nlohmann::json j = good;
    edit(j);
    core::write_text_file(path, j.dump());
    try {
      LcshModel::load(path);
      ADD_FAILURE() << "loaded: " << fragment;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(path, 0), 0u) << what;
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
    }
  };
  expect_error([](nlohmann::json& j) { j["format"] = 1; }, "not a clothsense lying model");
  expect_error([](nlohmann::json& j) { j["format_version"] = "x"; }, "format version \"x\"");
  expect_error([](nlohmann::json& j) { j["feature_dimension"] = 1e300; }, "must be an integer");
  expect_error([](nlohmann::json& j) { j["characteristic_svms"][0]["dimension"] = -5; }, "dimension must be >= 0");
  expect_error([](nlohmann::json& j) { j["characteristic_svms"][0]["support_indices"][0] = 1e20; },
               "must be an integer");
  expect_error([](nlohmann::json& j) { j["options"]["selection_folds"] = 3e9; }, "must be an integer");
  core::write_text_file(path, "[1, 2]");
  EXPECT_THROW(LcshModel::load(path), Error);
}

}  // namespace
}  // namespace clothsense::classification

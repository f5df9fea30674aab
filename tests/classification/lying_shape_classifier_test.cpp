#include "clothsense/classification/lying_shape_classifier.hpp"

#include <gtest/gtest.h>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "support/outline_masks.hpp"
#include "support/test_paths.hpp"

namespace clothsense::classification {
namespace {

using testing::Outline;

// An outline of kind `o` at a random angle, size, place and side up, seen flat at a random depth.
features::LyingShape random_instance(Outline o, core::Rng& rng) {
  const double angle = rng.uniform(0.0, 6.283), scale = rng.uniform(0.9, 1.3), z = rng.uniform(1.0, 1.2);
  const cv::Point2d centre(rng.uniform(250.0, 390.0), rng.uniform(200.0, 280.0));
  const cv::Mat m = testing::outline_mask(o, {640, 480}, centre, scale / z, angle, rng.uniform(0.0, 1.0) < 0.5);
  return features::lying_shape(testing::flat_frame(m, z), m);
}

TEST(LyingShapeClassifier, TellsOutlinesApartOnNewInstances) {
  core::Rng rng(7);
  const std::vector<std::pair<Outline, std::string>> kinds = {
      {Outline::kShirt, "shirt"}, {Outline::kPants, "pants"}, {Outline::kRectangle, "cloth"}};
  std::vector<features::LyingShape> train;
  std::vector<std::string> labels;
  for (int i = 0; i < 12; ++i)
    for (const auto& [o, name] : kinds) {
      train.push_back(random_instance(o, rng));
      labels.push_back(name);
    }
  const LyingShapeClassifier c = LyingShapeClassifier::train(train, labels);
  EXPECT_EQ(c.categories(), (std::vector<std::string>{"cloth", "pants", "shirt"}));
  int right = 0, total = 0;
  for (int i = 0; i < 8; ++i)
    for (const auto& [o, name] : kinds) {
      const features::LyingShape a = random_instance(o, rng), b = random_instance(o, rng);
      right += c.classify({&a, &b}) == name;
      ++total;
      const std::vector<double> p = c.probabilities(a);
      double sum = 0;
      for (double v : p) sum += v;
      EXPECT_NEAR(sum, 1.0, 1e-9);
    }
  EXPECT_EQ(right, total);
}

TEST(LyingShapeClassifier, RejectsBadInput) {
  core::Rng rng(3);
  const features::LyingShape shirt = random_instance(Outline::kShirt, rng);
  EXPECT_THROW(LyingShapeClassifier::train({shirt, shirt}, {"shirt", "shirt"}), Error);  // one category
  EXPECT_THROW(LyingShapeClassifier::train({shirt}, {"shirt", "pants"}), Error);         // count mismatch
  LyingShapeOptions o;
  o.C = 0;
  EXPECT_TRUE(o.validate().has_value());
  EXPECT_THROW(LyingShapeClassifier::train({shirt, shirt}, {"shirt", "pants"}, o), Error);
  o = {};
  o.probability_floor = 1;
  EXPECT_TRUE(o.validate().has_value());
  const features::LyingShape pants = random_instance(Outline::kPants, rng);
  const LyingShapeClassifier c = LyingShapeClassifier::train({shirt, pants, shirt, pants}, {"shirt", "pants", "shirt", "pants"});
  EXPECT_THROW(c.classify({}), Error);
  EXPECT_EQ(c.probabilities(features::LyingShape{}), (std::vector<double>{0.5, 0.5}));
}

// save / load: the same probabilities from the file; another kind of JSON file is told apart and refused.
TEST(LyingShapeClassifier, SavedModelLoadsWithTheSameProbabilities) {
  core::Rng rng(9);
  std::vector<features::LyingShape> train;
  std::vector<std::string> labels;
  for (int i = 0; i < 6; ++i)
    for (const auto& [o, name] : {std::pair{Outline::kShirt, "shirt"}, std::pair{Outline::kPants, "pants"}}) {
      train.push_back(random_instance(o, rng));
      labels.push_back(name);
    }
  const LyingShapeClassifier c = LyingShapeClassifier::train(train, labels);
  const auto dir = test::fresh_temp_dir("lying_outline_model");
  const std::string path = (dir / "m.json").string();
  c.save(path);
  ASSERT_TRUE(LyingShapeClassifier::is_model_file(path));
  const LyingShapeClassifier back = LyingShapeClassifier::load(path);
  EXPECT_EQ(back.categories(), c.categories());
  const features::LyingShape q = random_instance(Outline::kShirt, rng);
  EXPECT_EQ(back.probabilities(q), c.probabilities(q));
  const std::string other = (dir / "other.json").string();
  core::write_text_file(other, "{\"format\": \"clothsense.lying_model\"}");
  EXPECT_FALSE(LyingShapeClassifier::is_model_file(other));
  EXPECT_THROW(LyingShapeClassifier::load(other), Error);
  EXPECT_THROW(LyingShapeClassifier{}.save(path), Error);
}

// Characteristics known by construction: wrist hems on shirts only (shape), dark on the instances drawn dark, white
// on those drawn white (colour); the detectors must find each on new instances and not call absent ones present.
TEST(LyingCharacteristicDetectors, FindShapeAndColourCharacteristicsOnNewInstances) {
  core::Rng rng(11);
  using core::Characteristic;
  auto instance = [&](Outline o, bool dark, core::Characteristics* truth) {
    const double angle = rng.uniform(0.0, 6.283), scale = rng.uniform(0.9, 1.3), z = rng.uniform(1.0, 1.2);
    const cv::Point2d centre(rng.uniform(250.0, 390.0), rng.uniform(200.0, 280.0));
    const cv::Mat m = testing::outline_mask(o, {640, 480}, centre, scale / z, angle, rng.uniform(0.0, 1.0) < 0.5);
    core::RgbdFrame f = testing::flat_frame(m, z);
    f.color.setTo(dark ? cv::Scalar(40, 30, 25) : cv::Scalar(235, 240, 245), m);
    truth->reset();
    core::set(*truth, Characteristic::kWristHem, o == Outline::kShirt);
    core::set(*truth, Characteristic::kDarkColored, dark);
    core::set(*truth, Characteristic::kWhiteColored, !dark);
    return features::lying_shape(f, m);
  };
  std::vector<features::LyingShape> train;
  std::vector<core::Characteristics> truth;
  for (int i = 0; i < 20; ++i)
    for (Outline o : {Outline::kShirt, Outline::kPants, Outline::kRectangle}) {
      core::Characteristics c;
      train.push_back(instance(o, i % 2 == 0, &c));
      truth.push_back(c);
    }
  // A hard margin for this noiseless toy set; the defaults' C = 1 is tuned for the world's overlapping articles.
  LyingShapeOptions o = LyingCharacteristicDetectors::default_options();
  o.C = 16;
  const LyingCharacteristicDetectors d = LyingCharacteristicDetectors::train(train, truth, o);
  int wrong = 0;
  for (int i = 0; i < 6; ++i)
    for (Outline o : {Outline::kShirt, Outline::kPants, Outline::kRectangle}) {
      core::Characteristics c;
      const features::LyingShape a = instance(o, i % 2 == 1, &c), b = instance(o, i % 2 == 1, &c);
      const core::Characteristics said = d.detect({&a, &b});
      wrong += said != c;  // the 24 characteristics no training instance has are constant "absent"
      EXPECT_EQ(d.decision_values(a).size(), core::kCharacteristicCount);
    }
  EXPECT_EQ(wrong, 0);
}

TEST(LyingCharacteristicDetectors, RejectsBadInput) {
  core::Rng rng(5);
  const features::LyingShape shirt = random_instance(Outline::kShirt, rng);
  core::Characteristics c;
  EXPECT_THROW(LyingCharacteristicDetectors::train({shirt}, {c, c}), Error);                      // count mismatch
  EXPECT_THROW(LyingCharacteristicDetectors::train({features::LyingShape{}}, {c}), Error);        // nothing seen
  LyingShapeOptions o = LyingCharacteristicDetectors::default_options();
  o.color_weight = -1;
  EXPECT_THROW(LyingCharacteristicDetectors::train({shirt}, {c}, o), Error);
  const LyingCharacteristicDetectors d = LyingCharacteristicDetectors::train({shirt, shirt}, {c, c});
  EXPECT_THROW(d.detect({}), Error);
  EXPECT_THROW(d.decision_values(features::LyingShape{}), Error);
  EXPECT_EQ(d.detect({&shirt}), core::Characteristics{});  // every detector constant "absent"
}

}  // namespace
}  // namespace clothsense::classification

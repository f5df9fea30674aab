#include "clothsense/classification/lying_shape_classifier.hpp"

#include <gtest/gtest.h>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "support/outline_masks.hpp"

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

}  // namespace
}  // namespace clothsense::classification

#include "clothsense/classification/baseline_svm.hpp"

#include <gtest/gtest.h>

#include "clothsense/classification/characteristic_classifier.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::classification {
namespace {

/// Three well separated clusters (one per category) in 6-d, centres 4 sd apart per axis.
void clusters(core::Rng& rng, int per, Eigen::MatrixXd& X, std::vector<int>& labels) {
  const double centre[3][6] = {{0, 0, 0, 3, 3, 3}, {3, 3, 0, 0, 0, 3}, {0, 3, 3, 3, 0, 0}};
  X.resize(3 * per, 6);
  labels.clear();
  for (int i = 0; i < 3 * per; ++i) {
    const int w = i % 3;
    labels.push_back(w);
    for (int c = 0; c < 6; ++c) X(i, c) = centre[w][c] + rng.normal(0, 0.3);
  }
}

TEST(BaselineSvm, Seed31OneVersusAllIsPerfectOnSeparableClusters) {
  core::Rng rng(31);
  Eigen::MatrixXd X, Xt;
  std::vector<int> y, yt;
  clusters(rng, 20, X, y);
  clusters(rng, 20, Xt, yt);
  const BaselineSvm b = BaselineSvm::train(X, y, 4, SvmOptions{});  // category 3 has no article
  EXPECT_FALSE(b.present(3));
  for (int i = 0; i < Xt.rows(); ++i) {
    const BaselinePrediction p = b.predict(Xt.row(i).transpose());
    EXPECT_EQ(p.category, yt[static_cast<std::size_t>(i)]) << "test sample " << i;
    EXPECT_EQ(p.probability(3), -1.0);
  }
}

TEST(CharacteristicClassifier, Seed32EveryCharacteristicSvmIsPerfectOnSeparableClusters) {
  // Characteristic k is present in category (k mod 3) only, except k = 26 which no article has.
  core::Rng rng(32);
  Eigen::MatrixXd X, Xt;
  std::vector<int> y, yt;
  clusters(rng, 15, X, y);
  clusters(rng, 15, Xt, yt);
  auto chars = [](const std::vector<int>& labels) {
    std::vector<core::Characteristics> c(labels.size());
    for (std::size_t i = 0; i < labels.size(); ++i)
      for (int k = 0; k < 26; ++k) c[i].set(static_cast<std::size_t>(k), k % 3 == labels[i]);
    return c;
  };
  SvmOptions o;
  o.probability = false;
  const CharacteristicClassifier cc = CharacteristicClassifier::train(X, chars(y), o);
  EXPECT_TRUE(cc.svm(26).summary().constant);
  const auto truth = chars(yt);
  const Eigen::MatrixXd predicted = cc.predict_binary(Xt);
  EXPECT_TRUE(predicted.isApprox(characteristic_matrix(truth)));
  EXPECT_EQ(cc.predict(Xt.row(0).transpose()).present, truth[0]);
}

TEST(BaselineSvm, BadInputThrows) {
  EXPECT_THROW(BaselineSvm::train(Eigen::MatrixXd::Zero(3, 2), {0, 1}, 2, SvmOptions{}), Error);
  EXPECT_THROW(BaselineSvm::train(Eigen::MatrixXd::Zero(2, 2), {0, 3}, 2, SvmOptions{}), Error);
  EXPECT_THROW(CharacteristicClassifier::train(Eigen::MatrixXd::Zero(2, 2), {{}}, SvmOptions{}), Error);
}

}  // namespace
}  // namespace clothsense::classification

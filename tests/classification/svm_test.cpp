#include "clothsense/classification/svm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "support/test_paths.hpp"

namespace clothsense::classification {
namespace {

/// Two Gaussian blobs in `d` dimensions, means at ±separation on every axis, unit-free values.
void make_blobs(core::Rng& rng, int per_class, int d, double separation, double sd, Eigen::MatrixXd& X,
                std::vector<bool>& y) {
  X.resize(2 * per_class, d);
  y.assign(static_cast<std::size_t>(2 * per_class), false);
  for (int i = 0; i < 2 * per_class; ++i) {
    const bool pos = i % 2 == 0;
    y[static_cast<std::size_t>(i)] = pos;
    for (int c = 0; c < d; ++c) X(i, c) = (pos ? separation : -separation) + rng.normal(0.0, sd);
  }
}

double accuracy(const BinarySvm& svm, const Eigen::MatrixXd& X, const std::vector<bool>& y) {
  int ok = 0;
  for (int i = 0; i < X.rows(); ++i) ok += svm.predict(X.row(i).transpose()) == y[static_cast<std::size_t>(i)];
  return static_cast<double>(ok) / static_cast<double>(X.rows());
}

TEST(BinarySvm, Seed3SeparableBlobsAreClassifiedPerfectlyOnTrainingAndHeldOutData) {
  core::Rng rng(3);
  Eigen::MatrixXd X, Xt;
  std::vector<bool> y, yt;
  make_blobs(rng, 40, 5, 2.0, 0.5, X, y);   // gap of 8 sd between the means on each axis
  make_blobs(rng, 40, 5, 2.0, 0.5, Xt, yt);
  const BinarySvm svm = BinarySvm::train(X, y, SvmOptions{});
  EXPECT_EQ(accuracy(svm, X, y), 1.0);
  EXPECT_EQ(accuracy(svm, Xt, yt), 1.0);
  EXPECT_DOUBLE_EQ(svm.gamma(), 1.0 / 5);  // libsvm default 1/num_features
  EXPECT_GT(svm.summary().support_vectors, 0);
}

TEST(BinarySvm, Seed4XorClustersNeedTheKernelAndAreSeparated) {
  // Four clusters at (±1, ±1), label = sign(x0 * x1): not linearly separable.
  core::Rng rng(4);
  auto make = [&](Eigen::MatrixXd& X, std::vector<bool>& y) {
    X.resize(80, 2);
    y.resize(80);
    for (int i = 0; i < 80; ++i) {
      const double sx = (i % 2) ? 1.0 : -1.0, sy = (i / 2 % 2) ? 1.0 : -1.0;
      X(i, 0) = sx + rng.normal(0, 0.15);
      X(i, 1) = sy + rng.normal(0, 0.15);
      y[static_cast<std::size_t>(i)] = sx * sy > 0;
    }
  };
  Eigen::MatrixXd X, Xt;
  std::vector<bool> y, yt;
  make(X, y);
  make(Xt, yt);
  SvmOptions o;
  o.C = 10;
  const BinarySvm svm = BinarySvm::train(X, y, o);
  EXPECT_EQ(accuracy(svm, X, y), 1.0);
  EXPECT_EQ(accuracy(svm, Xt, yt), 1.0);
}

TEST(BinarySvm, Seed5FreeSupportVectorsLieOnTheMargin) {
  // KKT: a support vector with 0 < alpha < C has y f(x) = 1 (up to libsvm's stopping tolerance):
  // checks our decision function, its sign convention and rho against libsvm's solution.
  core::Rng rng(5);
  Eigen::MatrixXd X;
  std::vector<bool> y;
  make_blobs(rng, 30, 3, 0.6, 0.6, X, y);  // overlapping: bounded and free SVs
  SvmOptions o;
  o.probability = false;
  const BinarySvm svm = BinarySvm::train(X, y, o);
  constexpr double kMarginTol = 0.05;  // libsvm eps = 1e-3 on the gradient; margins agree to a few 1e-2
  int free_svs = 0;
  for (int k = 0; k < svm.support_vectors().rows(); ++k) {
    const double a = std::abs(svm.coefficients()(k));
    if (a > 1e-6 && a < o.C - 1e-6) {
      ++free_svs;
      const int row = svm.support_indices()[static_cast<std::size_t>(k)];
      const double label = y[static_cast<std::size_t>(row)] ? 1.0 : -1.0;
      EXPECT_NEAR(label * svm.decision_value(X.row(row).transpose()), 1.0, kMarginTol) << "SV " << k;
      EXPECT_EQ(svm.coefficients()(k) > 0, y[static_cast<std::size_t>(row)]);
    }
  }
  EXPECT_GT(free_svs, 0);
}

TEST(BinarySvm, Seed6ProbabilityIsMonotoneInTheDecisionValueAndAgreesWithTheSide) {
  core::Rng rng(6);
  Eigen::MatrixXd X;
  std::vector<bool> y;
  make_blobs(rng, 30, 2, 1.0, 0.5, X, y);
  const BinarySvm svm = BinarySvm::train(X, y, SvmOptions{});
  ASSERT_TRUE(svm.has_probability());
  EXPECT_LT(svm.sigmoid_A(), 0.0);  // P rises with f
  Eigen::VectorXd p(2), n(2);
  p << 1.5, 1.5;
  n << -1.5, -1.5;
  EXPECT_GT(svm.probability(p), 0.9);
  EXPECT_LT(svm.probability(n), 0.1);
}

TEST(PlattSigmoid, Seed7SolutionIsAStationaryPointOfTheRegularisedLikelihood) {
  core::Rng rng(7);
  std::vector<double> dec;
  std::vector<bool> y;
  for (int i = 0; i < 200; ++i) {
    const bool t = rng.bernoulli(0.4);
    y.push_back(t);
    dec.push_back((t ? 1.0 : -1.0) + rng.normal(0, 1.0));
  }
  const auto [A, B] = fit_platt_sigmoid(dec, y);
  double np = 0, nn = 0;
  for (bool t : y) (t ? np : nn) += 1;
  double g1 = 0, g2 = 0;  // gradient of the cross-entropy with Platt's targets
  for (std::size_t i = 0; i < dec.size(); ++i) {
    const double t = y[i] ? (np + 1) / (np + 2) : 1 / (nn + 2);
    const double p = 1 / (1 + std::exp(A * dec[i] + B));
    g1 += dec[i] * (t - p);
    g2 += t - p;
  }
  constexpr double kGradTol = 1e-4;  // [Lin07] stops at |g| < 1e-5 per component
  EXPECT_NEAR(g1, 0, kGradTol);
  EXPECT_NEAR(g2, 0, kGradTol);
  EXPECT_LT(A, 0);
}

TEST(BinarySvm, OneClassGivesAConstantModel) {
  Eigen::MatrixXd X = Eigen::MatrixXd::Random(6, 3);
  const BinarySvm all_pos = BinarySvm::train(X, std::vector<bool>(6, true), SvmOptions{});
  const BinarySvm all_neg = BinarySvm::train(X, std::vector<bool>(6, false), SvmOptions{});
  EXPECT_TRUE(all_pos.summary().constant);
  EXPECT_TRUE(all_pos.predict(Eigen::VectorXd::Zero(3)));
  EXPECT_FALSE(all_neg.predict(Eigen::VectorXd::Zero(3)));
  EXPECT_EQ(all_neg.probability(Eigen::VectorXd::Zero(3)), 0.0);
}

TEST(BinarySvm, Seed8SaveLoadRoundTripGivesIdenticalOutputs) {
  core::Rng rng(8);
  Eigen::MatrixXd X;
  std::vector<bool> y;
  make_blobs(rng, 20, 4, 0.8, 0.6, X, y);
  const BinarySvm svm = BinarySvm::train(X, y, SvmOptions{});
  const auto path = (test::fresh_temp_dir("svm") / "m.json").string();
  save_svm(path, svm);
  const BinarySvm back = load_svm(path);
  for (int i = 0; i < X.rows(); ++i) {
    EXPECT_EQ(back.decision_value(X.row(i).transpose()), svm.decision_value(X.row(i).transpose()));
    EXPECT_EQ(back.probability(X.row(i).transpose()), svm.probability(X.row(i).transpose()));
  }
}

TEST(BinarySvm, Seed9SameSeedSameModel) {
  core::Rng rng(9);
  Eigen::MatrixXd X;
  std::vector<bool> y;
  make_blobs(rng, 20, 4, 0.5, 0.6, X, y);
  const BinarySvm a = BinarySvm::train(X, y, SvmOptions{}), b = BinarySvm::train(X, y, SvmOptions{});
  EXPECT_EQ(a.sigmoid_A(), b.sigmoid_A());
  EXPECT_EQ(a.sigmoid_B(), b.sigmoid_B());
  EXPECT_EQ(a.rho(), b.rho());
}

TEST(BinarySvm, Seed10GridSearchRescuesBadlyScaledFeatures) {
  // Features in the 0..100 range of [Diss §3.3.4.4] with 50 dimensions: gamma = 1/50 makes the
  // kernel ~0 between any two samples, so the default model memorises and answers one class.
  core::Rng rng(10);
  auto make = [&](Eigen::MatrixXd& X, std::vector<bool>& y) {
    X.resize(60, 50);
    y.resize(60);
    for (int i = 0; i < 60; ++i) {
      const bool pos = i % 3 == 0;
      y[static_cast<std::size_t>(i)] = pos;
      for (int c = 0; c < 50; ++c) X(i, c) = std::clamp(50 + (pos ? 12.0 : -12.0) + rng.normal(0, 15), 0.0, 100.0);
    }
  };
  Eigen::MatrixXd X, Xt;
  std::vector<bool> y, yt;
  make(X, y);
  make(Xt, yt);
  SvmOptions o;
  o.probability = false;
  const BinarySvm plain = BinarySvm::train(X, y, o);
  o.grid_search = true;
  const BinarySvm tuned = BinarySvm::train(X, y, o);
  EXPECT_LT(accuracy(plain, Xt, yt), 0.8);
  EXPECT_EQ(accuracy(tuned, Xt, yt), 1.0);
  EXPECT_GT(tuned.summary().grid_score, 0.95);
}

TEST(BinarySvm, BadInputThrows) {
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(3, 2);
  EXPECT_THROW(BinarySvm::train(X, {true, false}, SvmOptions{}), Error);
  SvmOptions bad;
  bad.C = 0;
  EXPECT_THROW(BinarySvm::train(X, {true, false, true}, bad), Error);
  X(0, 0) = std::nan("");
  EXPECT_THROW(BinarySvm::train(X, {true, false, true}, SvmOptions{}), Error);
  const BinarySvm ok = BinarySvm::train(Eigen::MatrixXd::Identity(2, 2), {true, false}, SvmOptions{});
  EXPECT_THROW(ok.decision_value(Eigen::VectorXd::Zero(3)), Error);
}

// load_svm read "format" with json::value, which throws a json exception on a non-object or a non-string.
TEST(BinarySvm, MalformedSvmFilesAreErrors) {
  const auto dir = clothsense::test::fresh_temp_dir("bad_svm");
  const std::string path = (dir / "svm.json").string();
  for (const char* text : {"[1, 2]", R"({"format": 1})", R"({"format": "clothsense.svm"})",
                           R"({"format": "clothsense.svm", "format_version": 1})"}) {
    std::ofstream(path) << text;
    EXPECT_THROW(load_svm(path), Error) << text;
  }
}

}  // namespace
}  // namespace clothsense::classification

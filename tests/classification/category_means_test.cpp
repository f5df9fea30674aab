#include "clothsense/classification/category_means.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "clothsense/core/error.hpp"

namespace clothsense::classification {
namespace {

TEST(CategoryMeans, MeansAreTheAveragesOfEachCategorysVectors) {
  Eigen::MatrixXd V(5, 3);
  V << 1, 0, 1,  //
      1, 1, 0,   //
      0, 0, 1,   //
      0, 1, 1,   //
      1, 1, 1;
  const CategoryMeans m = CategoryMeans::fit(V, {0, 0, 1, 1, 1}, 3);
  EXPECT_TRUE(m.means().row(0).isApprox(Eigen::RowVector3d(1, 0.5, 0.5)));
  EXPECT_TRUE(m.means().row(1).isApprox(Eigen::RowVector3d(1.0 / 3, 2.0 / 3, 1)));
  EXPECT_TRUE(m.present(0));
  EXPECT_FALSE(m.present(2));  // no training article
  EXPECT_TRUE(std::isinf(m.distances(Eigen::Vector3d(0, 0, 0))(2)));
}

TEST(CategoryMeans, NearestMeanOnConstructedVectors) {
  // Means (1,0,0), (0,1,0), (0,0,1): a vector goes to the axis it is closest to.
  const CategoryMeans m = CategoryMeans::fit(Eigen::Matrix3d::Identity(), {0, 1, 2}, 3);
  EXPECT_EQ(m.nearest(Eigen::Vector3d(0.9, 0.2, 0.1)), 0);
  EXPECT_EQ(m.nearest(Eigen::Vector3d(0.1, 0.6, 0.5)), 1);
  EXPECT_EQ(m.nearest(Eigen::Vector3d(0, 0.4, 0.45)), 2);
  EXPECT_EQ(m.nearest(Eigen::Vector3d(0.5, 0.5, 0)), 0);  // tie -> lower index
  EXPECT_NEAR(m.distances(Eigen::Vector3d(1, 1, 0))(2), std::sqrt(3.0), 1e-12);
}

TEST(CategoryMeans, MaskZeroesOnlyTheMeanNotTheVector) {
  // [Diss §3.6.4]: with S_1 = (1, 0, 1) the mean of category 1 becomes (0, 0, 0); the test vector
  // keeps its values, so distance = ||x||.
  const CategoryMeans m = CategoryMeans::fit(Eigen::Matrix3d::Identity(), {0, 1, 2}, 3);
  Eigen::MatrixXd masks = m.full_masks();
  masks(1, 1) = 0;
  const Eigen::Vector3d x(0.2, 0.9, 0.1);
  EXPECT_EQ(m.nearest(x), 1);
  EXPECT_NEAR(m.distances(x, masks)(1), x.norm(), 1e-12);
  EXPECT_NEAR(m.distances(x, masks)(0), (x - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);  // others unmasked
}

TEST(CategoryMeans, BadInputThrows) {
  EXPECT_THROW(CategoryMeans::fit(Eigen::MatrixXd::Zero(2, 3), {0}, 2), Error);
  EXPECT_THROW(CategoryMeans::fit(Eigen::MatrixXd::Zero(2, 3), {0, 2}, 2), Error);
  const CategoryMeans m = CategoryMeans::fit(Eigen::MatrixXd::Zero(2, 3), {0, 1}, 2);
  EXPECT_THROW(m.nearest(Eigen::VectorXd::Zero(4)), Error);
  EXPECT_THROW(m.nearest(Eigen::VectorXd::Zero(3), Eigen::MatrixXd::Ones(3, 3)), Error);
}

}  // namespace
}  // namespace clothsense::classification

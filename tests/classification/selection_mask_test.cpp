#include "clothsense/classification/selection_mask.hpp"

#include <gtest/gtest.h>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::classification {
namespace {

// The construction of the tests below: the means come from ground-truth characteristics (as in
// [Diss §3.6.3]), the search classifies observed (predicted) vectors. A characteristic the
// observer cannot see is pure noise in the observed vectors while its ground-truth means differ
// between categories, so it pulls articles towards the wrong mean.

TEST(SelectionMask, TinyProblemNoiseCharacteristicIsRemoved) {
  // Two characteristics: k0 informative (A = 1, B = 0), k1 with ground-truth means A = 0, B = 1 but
  // observed as a fair coin. B article (0, n=0): |x - M_A|^2 = 1 = |x - M_B|^2, tie -> A: B's TPR
  // is 1/2 with the full mask. Zeroing k1 of M_B gives |x - S_B ⊙ M_B|^2 = n^2 < 1 + n^2: TPR 1.
  Eigen::MatrixXd gt(2, 2);
  gt << 1, 0,  //
      0, 1;
  const CategoryMeans means = CategoryMeans::fit(gt, {0, 1}, 2);
  Eigen::MatrixXd observed(8, 2);
  observed << 1, 0, 1, 1, 1, 0, 1, 1,  // A
      0, 0, 0, 1, 0, 0, 0, 1;          // B
  const std::vector<int> labels = {0, 0, 0, 0, 1, 1, 1, 1};
  const Eigen::VectorXd before = category_tprs(means, observed, labels);
  EXPECT_DOUBLE_EQ(before(0), 1.0);
  EXPECT_DOUBLE_EQ(before(1), 0.5);

  for (SelectionSearch search : {SelectionSearch::kBackwardElimination, SelectionSearch::kSinglePass}) {
    SelectionMaskOptions o;
    o.search = search;
    const SelectionMaskResult r = search_selection_masks(means, observed, labels, o);
    EXPECT_EQ(r.masks(1, 1), 0.0) << "noise kept in B";
    EXPECT_EQ(r.masks(0, 0), 1.0) << "A's informative characteristic removed";
    const Eigen::VectorXd after = category_tprs(means, observed, labels, r.masks);
    EXPECT_DOUBLE_EQ(after(1), 1.0);
    EXPECT_DOUBLE_EQ(after(0), 1.0);
    ASSERT_EQ(r.curves[1].score.size(), 3u);
    EXPECT_DOUBLE_EQ(r.curves[1].score[0], 0.5);
  }
  // Backward elimination removes k1 first for B (score 1.0), Fig. 3.25's curve.
  const SelectionMaskResult r = search_selection_masks(means, observed, labels);
  EXPECT_EQ(r.curves[1].order[0], 1);
  EXPECT_DOUBLE_EQ(r.curves[1].score[1], 1.0);
}

TEST(SelectionMask, Seed21RandomProblemNoiseCharacteristicIsRemovedAndTprDoesNotDrop) {
  // Three categories, 4 informative characteristics observed with 10 % bit flips, characteristic
  // 4 with ground truth 1 in category 0 only but observed as a fair coin everywhere.
  core::Rng rng(21);
  const int m = 5, K = 3, per = 40;
  const double pattern[3][4] = {{1, 1, 0, 0}, {0, 1, 1, 0}, {0, 0, 1, 1}};
  Eigen::MatrixXd gt(K * per, m), observed(K * per, m);
  std::vector<int> labels;
  for (int i = 0; i < K * per; ++i) {
    const int w = i % K;
    labels.push_back(w);
    for (int k = 0; k < 4; ++k) {
      gt(i, k) = pattern[w][k];
      observed(i, k) = rng.bernoulli(0.1) ? 1 - pattern[w][k] : pattern[w][k];
    }
    gt(i, 4) = w == 0 ? 1 : 0;
    observed(i, 4) = rng.bernoulli(0.5) ? 1 : 0;
  }
  const CategoryMeans means = CategoryMeans::fit(gt, labels, K);
  for (SelectionOrder order : {SelectionOrder::kSequential, SelectionOrder::kIndependent}) {
    SelectionMaskOptions o;
    o.order = order;
    const SelectionMaskResult r = search_selection_masks(means, observed, labels, o);
    EXPECT_EQ(r.masks(0, 4), 0.0) << "the noise characteristic survived in category 0";
    for (int w = 0; w < K; ++w) {
      const SelectionCurve& c = r.curves[static_cast<std::size_t>(w)];
      ASSERT_EQ(c.score.size(), static_cast<std::size_t>(m + 1));
      // What w's search saw: the earlier categories' final masks (sequential) or none.
      Eigen::MatrixXd context = Eigen::MatrixXd::Ones(K, m);
      if (order == SelectionOrder::kSequential)
        for (int v = 0; v < w; ++v) context.row(v) = r.masks.row(v);
      EXPECT_DOUBLE_EQ(c.score[0], category_tprs(means, observed, labels, context)(w));
      context.row(w) = r.masks.row(w);
      const double chosen = c.score[static_cast<std::size_t>(c.chosen_steps)];
      EXPECT_DOUBLE_EQ(category_tprs(means, observed, labels, context)(w), chosen);
      // The chosen step is the last peak of the curve.
      for (std::size_t k = 0; k < c.score.size(); ++k) {
        EXPECT_LE(c.score[k], chosen);
        if (k > static_cast<std::size_t>(c.chosen_steps)) {
          EXPECT_LT(c.score[k], chosen);
        }
      }
    }
    EXPECT_GT(r.curves[0].score[static_cast<std::size_t>(r.curves[0].chosen_steps)], r.curves[0].score[0]);
  }
}

TEST(SelectionMask, IndependentMasksCollapseOnAPerfectProblemSequentialOnesDoNot) {
  // Three categories with disjoint characteristic patterns, observed perfectly. Independently,
  // every category can zero its whole mean (its articles stay nearest to it while the others are
  // unmasked), so at test time all means are 0 and everything ties to category 0. Sequentially,
  // later categories see the earlier zeroed means and keep enough of theirs.
  Eigen::MatrixXd v(3, 6);
  v << 1, 1, 0, 0, 0, 0,  //
      0, 0, 1, 1, 0, 0,   //
      0, 0, 0, 0, 1, 1;
  const std::vector<int> labels = {0, 1, 2};
  const CategoryMeans means = CategoryMeans::fit(v, labels, 3);
  SelectionMaskOptions o;
  o.order = SelectionOrder::kIndependent;
  const SelectionMaskResult ind = search_selection_masks(means, v, labels, o);
  EXPECT_EQ(ind.masks.sum(), 0.0);
  EXPECT_DOUBLE_EQ(category_tprs(means, v, labels, ind.masks).mean(), 1.0 / 3);
  const SelectionMaskResult seq = search_selection_masks(means, v, labels);
  EXPECT_DOUBLE_EQ(category_tprs(means, v, labels, seq.masks).mean(), 1.0);
}

TEST(SelectionMask, AbsentCategoryKeepsAFullMaskAndNoCurve) {
  const CategoryMeans means = CategoryMeans::fit(Eigen::MatrixXd::Identity(2, 3), {0, 1}, 3);
  const SelectionMaskResult r = search_selection_masks(means, Eigen::MatrixXd::Identity(2, 3), {0, 1});
  EXPECT_TRUE(r.curves[2].score.empty());
  EXPECT_EQ(r.masks.row(2).sum(), 3.0);
}

TEST(SelectionMask, BadInputThrows) {
  const CategoryMeans means = CategoryMeans::fit(Eigen::MatrixXd::Identity(2, 3), {0, 1}, 2);
  EXPECT_THROW(search_selection_masks(means, Eigen::MatrixXd::Identity(2, 2), {0, 1}), Error);
  EXPECT_THROW(search_selection_masks(means, Eigen::MatrixXd::Identity(2, 3), {0, 5}), Error);
}

}  // namespace
}  // namespace clothsense::classification

#pragma once
/// \file selection_mask.hpp
/// The S level of L-C-S-H [Diss §3.3.5.2, §3.6.4, Algorithm 1]: for each category w a binary
/// selection mask S_w over the characteristics; S_w ⊙ M_w replaces the category's mean vector in the
/// nearest-mean rule of category_means.hpp. The mask is found on the training set by zeroing one
/// characteristic of M_w at a time and keeping it zeroed while the training classification rate
/// does not drop.
///
/// [Diss §3.3.5.2] describes iterations: each zeroes every remaining characteristic in turn and
/// permanently zeroes the one whose removal gives the highest rate; the rate rises to a peak and
/// then falls to 0 as the rest are removed (Fig. 3.25 plots this curve). [Diss §3.6.4]: the mask is
/// taken at "the least amount of remaining characteristics that produce the highest TPR". That is
/// SelectionSearch::kBackwardElimination (the default). [Diss] Algorithm 1, read literally, makes a
/// single pass over the characteristics in Table 3.2 order, zeroing characteristic i when
/// Result(mask without i) >= Result(current mask): SelectionSearch::kSinglePass.
///
/// Result(.) is the true positive rate of category w on the training vectors (the fraction of its
/// training articles the masked nearest-mean rule assigns to w) [Diss Algorithm 1, Fig. 3.25].
/// [Diss] runs Algorithm 1 once per category and does not say what the other categories' means
/// look like meanwhile. SelectionOrder::kSequential (default, our reading of "running the new
/// selection mask on the training set"): categories are searched in index order, each with the
/// masks already chosen for the earlier ones applied and the later ones unmasked.
/// SelectionOrder::kIndependent: every search sees the other means unmasked; the masks can then
/// collapse together (each category may zero all its characteristics while the others are
/// unmasked, and at test time all are zero). SelectionObjective::kMeanTpr (ours) scores a mask by
/// the mean TPR over all categories instead, so a category cannot raise its own rate by pulling
/// in the others' articles.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/classification/category_means.hpp"

namespace clothsense::classification {

enum class SelectionSearch { kBackwardElimination, kSinglePass };
enum class SelectionObjective { kCategoryTpr, kMeanTpr };
enum class SelectionOrder { kSequential, kIndependent };

struct SelectionMaskOptions {
  SelectionSearch search = SelectionSearch::kBackwardElimination;  ///< [Diss §3.3.5.2, §3.6.4]
  SelectionObjective objective = SelectionObjective::kCategoryTpr;  ///< [Diss Algorithm 1] Result(.)
  SelectionOrder order = SelectionOrder::kSequential;
  std::optional<std::string> validate() const { return std::nullopt; }
};

/// One category's search (Fig. 3.25's curve).
struct SelectionCurve {
  /// kBackwardElimination: the characteristics in the order they were zeroed (all m of them);
  /// kSinglePass: the characteristics considered, in Table 3.2 order (all m).
  std::vector<int> order;
  /// score[k] = the objective after the first k steps (k = 0: nothing zeroed); m + 1 values.
  /// For kSinglePass a step that kept its characteristic leaves the score unchanged.
  std::vector<double> score;
  int chosen_steps = 0;  ///< steps applied in the final mask (kBackwardElimination: the last peak)
  int removed = 0;       ///< characteristics zeroed in the final mask
};

struct SelectionMaskResult {
  Eigen::MatrixXd masks;                ///< num_categories × m, 1 = kept (rows of absent categories all 1)
  std::vector<SelectionCurve> curves;   ///< per category; empty for a category without training articles
};

/// Searches every category's mask on the training vectors `vectors` (one row per article, m
/// characteristics) with true categories `labels`, against the means `means`. Throws
/// clothsense::Error on mismatched sizes or labels out of range.
SelectionMaskResult search_selection_masks(const CategoryMeans& means, const Eigen::MatrixXd& vectors,
                                           const std::vector<int>& labels, const SelectionMaskOptions& options = {});

/// True positive rate of every category (NaN where no vector has that label) when `vectors` are
/// classified by nearest masked mean; `masks` empty = all ones.
Eigen::VectorXd category_tprs(const CategoryMeans& means, const Eigen::MatrixXd& vectors, const std::vector<int>& labels,
                              const Eigen::MatrixXd& masks = Eigen::MatrixXd());

}  // namespace clothsense::classification

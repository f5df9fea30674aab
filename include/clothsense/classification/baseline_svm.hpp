#pragma once
/// \file baseline_svm.hpp
/// The baseline of [Diss §3.6.2]: one-versus-all RBF SVMs on the low-level feature vector, one per
/// category, each giving a probability; the article goes to the category of the highest one.
/// ("seven SVMs are trained in order to provide a probability value for each input vector ...
/// One-Versus-All (OVA)".)

#include <Eigen/Core>
#include <vector>

#include "clothsense/classification/svm.hpp"
#include "clothsense/core/progress.hpp"

namespace clothsense::classification {

struct BaselinePrediction {
  int category = -1;            ///< argmax of probability (ties: lower index)
  Eigen::VectorXd probability;  ///< P(category w | x) of SVM w vs. all (−1 for a category without training articles)
};

class BaselineSvm {
 public:
  BaselineSvm() = default;

  /// One SVM per category in [0, num_categories) on the rows of X; SVM w is trained with the
  /// articles of w positive and all others negative. A category without training articles gets
  /// no SVM and is never predicted. Throws clothsense::Error on a size mismatch, a label out of
  /// range or invalid options.
  static BaselineSvm train(const Eigen::MatrixXd& X, const std::vector<int>& labels, int num_categories,
                           const SvmOptions& options, const core::ProgressFn& progress = {});
  static BaselineSvm from_svms(std::vector<BinarySvm> svms, std::vector<bool> present);

  BaselinePrediction predict(const Eigen::VectorXd& x) const;

  int num_categories() const { return static_cast<int>(svms_.size()); }
  bool present(int w) const { return present_.at(static_cast<std::size_t>(w)); }
  const std::vector<bool>& present_categories() const { return present_; }
  const std::vector<BinarySvm>& svms() const { return svms_; }

 private:
  std::vector<BinarySvm> svms_;  ///< untrained where the category is absent
  std::vector<bool> present_;
};

}  // namespace clothsense::classification

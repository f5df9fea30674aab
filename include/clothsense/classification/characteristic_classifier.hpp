#pragma once
/// \file characteristic_classifier.hpp
/// The C level of L-C-S-H [Diss §3.3.5.1, Fig. A.2 step 2, Fig. A.3 step 1]: one two-class RBF SVM
/// per characteristic of [Diss Table 3.2] (27), each deciding from the low-level feature vector
/// whether the article has that characteristic. [Diss §3.6.1]: "The resulting values from each SVM
/// ranges from -1 -> +1, with a deciding threshold of 0": the output vector is binary,
/// c_k = [f_k(x) > 0].

#include <Eigen/Core>
#include <vector>

#include "clothsense/classification/svm.hpp"
#include "clothsense/core/clothing.hpp"
#include "clothsense/core/progress.hpp"

namespace clothsense::classification {

struct CharacteristicPrediction {
  core::Characteristics present;  ///< c_k = [f_k(x) > 0]
  Eigen::VectorXd probability;    ///< P(c_k = 1 | x), 27 values (Platt; hard 0/1 without)
  Eigen::VectorXd decision;       ///< f_k(x), 27 values
  /// The binary vector as 27 doubles (the H level's input).
  Eigen::VectorXd binary() const;
};

class CharacteristicClassifier {
 public:
  CharacteristicClassifier() = default;

  /// Trains the 27 SVMs on the rows of `X` (articles × features) with the articles' true
  /// characteristics. SVM k's inner-fold seed is derived from options.seed and k. Throws
  /// clothsense::Error on a size mismatch or invalid options.
  static CharacteristicClassifier train(const Eigen::MatrixXd& X, const std::vector<core::Characteristics>& y,
                                        const SvmOptions& options, const core::ProgressFn& progress = {});
  /// From 27 trained SVMs (for loading a model).
  static CharacteristicClassifier from_svms(std::vector<BinarySvm> svms);

  CharacteristicPrediction predict(const Eigen::VectorXd& x) const;
  /// predict(x).binary() for every row of X (articles × 27).
  Eigen::MatrixXd predict_binary(const Eigen::MatrixXd& X) const;

  const BinarySvm& svm(int k) const { return svms_.at(static_cast<std::size_t>(k)); }
  const std::vector<BinarySvm>& svms() const { return svms_; }
  int dimension() const { return svms_.empty() ? 0 : svms_[0].dimension(); }

 private:
  std::vector<BinarySvm> svms_;
};

/// Ground-truth characteristic bits as an articles × 27 matrix of 0/1.
Eigen::MatrixXd characteristic_matrix(const std::vector<core::Characteristics>& y);

}  // namespace clothsense::classification

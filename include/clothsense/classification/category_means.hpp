#pragma once
/// \file category_means.hpp
/// The H level of L-C-S-H [Diss §3.3.6, Fig. A.2 step 3, Fig. A.3 step 2]: the characteristic
/// vectors of the training articles of each category are averaged into one mean vector per
/// category, and an article goes to the category whose (masked) mean is nearest.
///
///   M_w = (1 / |A_w|) sum_{a in A_w} c_a                     (A_w = training articles of category w)
///   category(x) = argmin_w || x - S_w ⊙ M_w ||_2              (S_w = selection mask of w, 1 = kept)
///
/// [Diss §3.6.4]: "Characteristic values for the mean category vector in the training set are the
/// only values that are zeroed out ... the testing vectors are not changed". [Diss] trains the
/// means on the ground-truth characteristic vectors of the training articles [Diss §3.6.3].
/// [Diss] does not name the distance; we use the Euclidean one (ties go to the lower category index).

#include <Eigen/Core>
#include <vector>

namespace clothsense::classification {

class CategoryMeans {
 public:
  CategoryMeans() = default;

  /// `vectors`: one row per training article (m characteristics, 0/1 or probabilities);
  /// `labels`: its category in [0, num_categories). A category without training articles has no
  /// mean and is never chosen. Throws clothsense::Error on a size mismatch, a label out of range,
  /// a non-finite value or no articles at all.
  static CategoryMeans fit(const Eigen::MatrixXd& vectors, const std::vector<int>& labels, int num_categories);
  /// From stored means (rows) and which categories have one (for loading a model).
  static CategoryMeans from_means(Eigen::MatrixXd means, std::vector<bool> present);

  int num_categories() const { return static_cast<int>(means_.rows()); }
  int dimension() const { return static_cast<int>(means_.cols()); }
  bool present(int category) const { return present_.at(static_cast<std::size_t>(category)); }
  const std::vector<bool>& present_categories() const { return present_; }
  const Eigen::MatrixXd& means() const { return means_; }  ///< num_categories × m; absent rows are 0

  /// All-ones masks (L-C-H): num_categories × m.
  Eigen::MatrixXd full_masks() const { return Eigen::MatrixXd::Ones(means_.rows(), means_.cols()); }

  /// || x - S_w ⊙ M_w || for every category (+infinity where absent). `masks` num_categories × m
  /// with 1 = characteristic kept; an empty matrix means all ones.
  Eigen::VectorXd distances(const Eigen::VectorXd& x, const Eigen::MatrixXd& masks = Eigen::MatrixXd()) const;
  /// argmin of distances(); ties go to the lower index.
  int nearest(const Eigen::VectorXd& x, const Eigen::MatrixXd& masks = Eigen::MatrixXd()) const;

 private:
  void check(const Eigen::VectorXd& x, const Eigen::MatrixXd& masks) const;
  Eigen::MatrixXd means_;
  std::vector<bool> present_;
};

}  // namespace clothsense::classification

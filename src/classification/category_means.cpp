#include "clothsense/classification/category_means.hpp"

#include <limits>
#include <string>

#include "clothsense/core/error.hpp"

namespace clothsense::classification {

CategoryMeans CategoryMeans::fit(const Eigen::MatrixXd& vectors, const std::vector<int>& labels, int num_categories) {
  if (num_categories <= 0) throw Error("CategoryMeans::fit", "need at least one category");
  if (vectors.rows() == 0) throw Error("CategoryMeans::fit", "no training articles");
  if (static_cast<std::size_t>(vectors.rows()) != labels.size())
    throw Error("CategoryMeans::fit", std::to_string(vectors.rows()) + " vectors but " + std::to_string(labels.size()) + " labels");
  if (!vectors.allFinite()) throw Error("CategoryMeans::fit", "a characteristic value is not finite");
  CategoryMeans m;
  m.means_ = Eigen::MatrixXd::Zero(num_categories, vectors.cols());
  std::vector<int> count(static_cast<std::size_t>(num_categories), 0);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const int w = labels[i];
    if (w < 0 || w >= num_categories)
      throw Error("CategoryMeans::fit", "label " + std::to_string(w) + " of article " + std::to_string(i) + " is out of range");
    m.means_.row(w) += vectors.row(static_cast<Eigen::Index>(i));
    ++count[static_cast<std::size_t>(w)];
  }
  m.present_.assign(static_cast<std::size_t>(num_categories), false);
  for (int w = 0; w < num_categories; ++w)
    if (count[static_cast<std::size_t>(w)] > 0) {
      m.means_.row(w) /= count[static_cast<std::size_t>(w)];  // [Diss §3.3.6] M_w = mean of c_a over A_w
      m.present_[static_cast<std::size_t>(w)] = true;
    }
  return m;
}

CategoryMeans CategoryMeans::from_means(Eigen::MatrixXd means, std::vector<bool> present) {
  if (static_cast<std::size_t>(means.rows()) != present.size() || means.rows() == 0)
    throw Error("CategoryMeans", "need one presence flag per mean, and at least one mean");
  CategoryMeans m;
  m.means_ = std::move(means);
  m.present_ = std::move(present);
  return m;
}

void CategoryMeans::check(const Eigen::VectorXd& x, const Eigen::MatrixXd& masks) const {
  if (means_.rows() == 0) throw Error("CategoryMeans", "not fitted");
  if (x.size() != means_.cols())
    throw Error("CategoryMeans", "vector has " + std::to_string(x.size()) + " characteristics, means have " +
                                     std::to_string(means_.cols()));
  if (masks.size() != 0 && (masks.rows() != means_.rows() || masks.cols() != means_.cols()))
    throw Error("CategoryMeans", "masks must be num_categories × characteristics");
}

Eigen::VectorXd CategoryMeans::distances(const Eigen::VectorXd& x, const Eigen::MatrixXd& masks) const {
  check(x, masks);
  Eigen::VectorXd d(means_.rows());
  for (int w = 0; w < means_.rows(); ++w) {
    if (!present_[static_cast<std::size_t>(w)]) {
      d(w) = std::numeric_limits<double>::infinity();
      continue;
    }
    // [Diss §3.3.6, §3.6.4] || x - S_w ⊙ M_w ||: only the mean is masked, the test vector is not.
    const Eigen::VectorXd mean = masks.size() == 0 ? Eigen::VectorXd(means_.row(w).transpose())
                                                   : Eigen::VectorXd(means_.row(w).cwiseProduct(masks.row(w)).transpose());
    d(w) = (x - mean).norm();
  }
  return d;
}

int CategoryMeans::nearest(const Eigen::VectorXd& x, const Eigen::MatrixXd& masks) const {
  const Eigen::VectorXd d = distances(x, masks);
  int best = -1;
  for (int w = 0; w < d.size(); ++w)
    if (present_[static_cast<std::size_t>(w)] && (best < 0 || d(w) < d(best))) best = w;
  return best;
}

}  // namespace clothsense::classification

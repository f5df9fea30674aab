#include "clothsense/classification/selection_mask.hpp"

#include <cmath>
#include <limits>

#include "clothsense/core/error.hpp"

namespace clothsense::classification {

namespace {

void check_inputs(const CategoryMeans& means, const Eigen::MatrixXd& vectors, const std::vector<int>& labels,
                  const std::string& where) {
  if (means.num_categories() == 0) throw Error(where, "means are not fitted");
  if (vectors.cols() != means.dimension())
    throw Error(where, "vectors have " + std::to_string(vectors.cols()) + " characteristics, means " +
                           std::to_string(means.dimension()));
  if (static_cast<std::size_t>(vectors.rows()) != labels.size()) throw Error(where, "one label per vector needed");
  for (int l : labels)
    if (l < 0 || l >= means.num_categories()) throw Error(where, "label " + std::to_string(l) + " out of range");
}

/// Scores masks of one category w, the other categories' means fixed and unmasked.
class CategoryMaskScorer {
 public:
  /// `other_masks`: the masks the other categories' means carry meanwhile (rows; w's row unused).
  CategoryMaskScorer(const CategoryMeans& means, const Eigen::MatrixXd& vectors, const std::vector<int>& labels, int w,
                     SelectionObjective objective, const Eigen::MatrixXd& other_masks)
      : means_(means), X_(vectors), labels_(labels), w_(w), objective_(objective) {
    const int n = static_cast<int>(X_.rows());
    other_d_.assign(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
    other_c_.assign(static_cast<std::size_t>(n), -1);
    for (int i = 0; i < n; ++i)
      for (int c = 0; c < means.num_categories(); ++c) {
        if (c == w || !means.present(c)) continue;
        const double d = (X_.row(i) - means.means().row(c).cwiseProduct(other_masks.row(c))).norm();
        if (other_c_[static_cast<std::size_t>(i)] < 0 || d < other_d_[static_cast<std::size_t>(i)]) {
          other_d_[static_cast<std::size_t>(i)] = d;
          other_c_[static_cast<std::size_t>(i)] = c;
        }
      }
    count_.assign(static_cast<std::size_t>(means.num_categories()), 0);
    for (int l : labels_) ++count_[static_cast<std::size_t>(l)];
  }

  /// The objective with S_w = `mask` (1 = kept).
  double score(const Eigen::VectorXd& mask) const {
    const Eigen::RowVectorXd mean = means_.means().row(w_).cwiseProduct(mask.transpose());
    std::vector<int> hits(count_.size(), 0);
    for (int i = 0; i < X_.rows(); ++i) {
      const double dw = (X_.row(i) - mean).norm();
      const double od = other_d_[static_cast<std::size_t>(i)];
      const int oc = other_c_[static_cast<std::size_t>(i)];
      // nearest(): strict minimum, ties to the lower index.
      const int pred = (oc < 0 || dw < od || (dw == od && w_ < oc)) ? w_ : oc;
      if (pred == labels_[static_cast<std::size_t>(i)]) ++hits[static_cast<std::size_t>(pred)];
    }
    if (objective_ == SelectionObjective::kCategoryTpr)
      return count_[static_cast<std::size_t>(w_)] > 0
                 ? static_cast<double>(hits[static_cast<std::size_t>(w_)]) / count_[static_cast<std::size_t>(w_)]
                 : 0.0;
    double s = 0;
    int k = 0;
    for (std::size_t c = 0; c < count_.size(); ++c)
      if (count_[c] > 0) {
        s += static_cast<double>(hits[c]) / count_[c];
        ++k;
      }
    return k > 0 ? s / k : 0.0;
  }

 private:
  const CategoryMeans& means_;
  const Eigen::MatrixXd& X_;
  const std::vector<int>& labels_;
  int w_;
  SelectionObjective objective_;
  std::vector<double> other_d_;
  std::vector<int> other_c_;
  std::vector<int> count_;
};

}  // namespace

Eigen::VectorXd category_tprs(const CategoryMeans& means, const Eigen::MatrixXd& vectors, const std::vector<int>& labels,
                              const Eigen::MatrixXd& masks) {
  check_inputs(means, vectors, labels, "category_tprs");
  const int K = means.num_categories();
  Eigen::VectorXd hits = Eigen::VectorXd::Zero(K), count = Eigen::VectorXd::Zero(K);
  for (int i = 0; i < vectors.rows(); ++i) {
    const int t = labels[static_cast<std::size_t>(i)];
    count(t) += 1;
    if (means.nearest(vectors.row(i).transpose(), masks) == t) hits(t) += 1;
  }
  Eigen::VectorXd tpr(K);
  for (int c = 0; c < K; ++c) tpr(c) = count(c) > 0 ? hits(c) / count(c) : std::numeric_limits<double>::quiet_NaN();
  return tpr;
}

SelectionMaskResult search_selection_masks(const CategoryMeans& means, const Eigen::MatrixXd& vectors,
                                           const std::vector<int>& labels, const SelectionMaskOptions& options) {
  if (auto err = options.validate()) throw Error("SelectionMaskOptions", *err);
  check_inputs(means, vectors, labels, "search_selection_masks");
  const int K = means.num_categories(), m = means.dimension();
  SelectionMaskResult result;
  result.masks = Eigen::MatrixXd::Ones(K, m);
  result.curves.resize(static_cast<std::size_t>(K));
  for (int w = 0; w < K; ++w) {
    if (!means.present(w)) continue;
    // kSequential: the masks found so far (categories before w) apply while w's is searched;
    // kIndependent: the other means stay unmasked.
    const Eigen::MatrixXd others =
        options.order == SelectionOrder::kSequential ? result.masks : Eigen::MatrixXd(Eigen::MatrixXd::Ones(K, m));
    const CategoryMaskScorer scorer(means, vectors, labels, w, options.objective, others);
    SelectionCurve& curve = result.curves[static_cast<std::size_t>(w)];
    Eigen::VectorXd mask = Eigen::VectorXd::Ones(m);
    curve.score.push_back(scorer.score(mask));
    if (options.search == SelectionSearch::kBackwardElimination) {
      // [Diss §3.3.5.2] each iteration zeroes every remaining characteristic in turn and keeps the
      // one whose removal scores highest (ties: the earlier in Table 3.2); the curve runs to the
      // empty mask (Fig. 3.25).
      for (int step = 0; step < m; ++step) {
        int best = -1;
        double best_score = -1;
        for (int k = 0; k < m; ++k) {
          if (mask(k) == 0.0) continue;
          mask(k) = 0.0;
          const double s = scorer.score(mask);
          mask(k) = 1.0;
          if (s > best_score) {
            best_score = s;
            best = k;
          }
        }
        mask(best) = 0.0;
        curve.order.push_back(best);
        curve.score.push_back(best_score);
      }
      // [Diss §3.6.4] the threshold is "the least amount of remaining characteristics that produce
      // the highest TPR": the last step at the peak.
      double peak = curve.score[0];
      for (double s : curve.score) peak = std::max(peak, s);
      for (int k = 0; k <= m; ++k)
        if (curve.score[static_cast<std::size_t>(k)] == peak) curve.chosen_steps = k;
      mask.setOnes();
      for (int k = 0; k < curve.chosen_steps; ++k) mask(curve.order[static_cast<std::size_t>(k)]) = 0.0;
      curve.removed = curve.chosen_steps;
    } else {
      // [Diss Algorithm 1] one pass in Table 3.2 order: zero characteristic i when
      // Result(mask without i) >= Result(current mask).
      double current = curve.score[0];
      for (int k = 0; k < m; ++k) {
        mask(k) = 0.0;
        const double s = scorer.score(mask);
        if (s >= current) {
          current = s;
          ++curve.removed;
        } else {
          mask(k) = 1.0;
        }
        curve.order.push_back(k);
        curve.score.push_back(current);
      }
      curve.chosen_steps = m;
    }
    result.masks.row(w) = mask.transpose();
  }
  return result;
}

}  // namespace clothsense::classification

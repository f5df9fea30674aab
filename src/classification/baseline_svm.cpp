#include "clothsense/classification/baseline_svm.hpp"

#include <string>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::classification {

BaselineSvm BaselineSvm::train(const Eigen::MatrixXd& X, const std::vector<int>& labels, int num_categories,
                               const SvmOptions& options, const core::ProgressFn& progress) {
  if (num_categories < 2) throw Error("BaselineSvm::train", "need at least two categories");
  if (static_cast<std::size_t>(X.rows()) != labels.size())
    throw Error("BaselineSvm::train", std::to_string(X.rows()) + " articles but " + std::to_string(labels.size()) + " labels");
  std::vector<int> count(static_cast<std::size_t>(num_categories), 0);
  for (int l : labels) {
    if (l < 0 || l >= num_categories) throw Error("BaselineSvm::train", "label " + std::to_string(l) + " out of range");
    ++count[static_cast<std::size_t>(l)];
  }
  BaselineSvm b;
  b.svms_.resize(static_cast<std::size_t>(num_categories));
  b.present_.assign(static_cast<std::size_t>(num_categories), false);
  for (int w = 0; w < num_categories; ++w) {
    core::report(progress, "baseline SVMs", static_cast<std::size_t>(w), static_cast<std::size_t>(num_categories));
    if (count[static_cast<std::size_t>(w)] == 0) continue;
    std::vector<bool> y(labels.size());
    for (std::size_t i = 0; i < labels.size(); ++i) y[i] = labels[i] == w;  // [Diss §3.6.2] w versus all
    SvmOptions o = options;
    o.seed = core::derive_seed(options.seed, 1000 + static_cast<std::uint64_t>(w));
    b.svms_[static_cast<std::size_t>(w)] = BinarySvm::train(X, y, o);
    b.present_[static_cast<std::size_t>(w)] = true;
  }
  core::report(progress, "baseline SVMs", static_cast<std::size_t>(num_categories), static_cast<std::size_t>(num_categories));
  return b;
}

BaselineSvm BaselineSvm::from_svms(std::vector<BinarySvm> svms, std::vector<bool> present) {
  if (svms.size() != present.size() || svms.size() < 2) throw Error("BaselineSvm", "need one presence flag per SVM, >= 2");
  for (std::size_t w = 0; w < svms.size(); ++w)
    if (present[w] && !svms[w].trained()) throw Error("BaselineSvm", "SVM " + std::to_string(w) + " is not trained");
  BaselineSvm b;
  b.svms_ = std::move(svms);
  b.present_ = std::move(present);
  return b;
}

BaselinePrediction BaselineSvm::predict(const Eigen::VectorXd& x) const {
  if (svms_.empty()) throw Error("BaselineSvm", "not trained");
  BaselinePrediction p;
  p.probability = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(svms_.size()), -1.0);
  for (std::size_t w = 0; w < svms_.size(); ++w) {
    if (!present_[w]) continue;
    const BinarySvm& s = svms_[w];
    // Probability of "w" from Platt's sigmoid; without one, the decision value ranks the classes.
    p.probability(static_cast<Eigen::Index>(w)) = s.has_probability() ? s.probability(x) : s.decision_value(x);
    if (p.category < 0 || p.probability(static_cast<Eigen::Index>(w)) > p.probability(p.category))
      p.category = static_cast<int>(w);
  }
  return p;
}

}  // namespace clothsense::classification

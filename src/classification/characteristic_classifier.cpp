#include "clothsense/classification/characteristic_classifier.hpp"

#include <string>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::classification {

Eigen::VectorXd CharacteristicPrediction::binary() const {
  Eigen::VectorXd b(core::kCharacteristicCount);
  for (int k = 0; k < core::kCharacteristicCount; ++k) b(k) = present.test(static_cast<std::size_t>(k)) ? 1.0 : 0.0;
  return b;
}

Eigen::MatrixXd characteristic_matrix(const std::vector<core::Characteristics>& y) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(y.size()), core::kCharacteristicCount);
  for (std::size_t i = 0; i < y.size(); ++i)
    for (int k = 0; k < core::kCharacteristicCount; ++k)
      m(static_cast<Eigen::Index>(i), k) = y[i].test(static_cast<std::size_t>(k)) ? 1.0 : 0.0;
  return m;
}

CharacteristicClassifier CharacteristicClassifier::train(const Eigen::MatrixXd& X,
                                                         const std::vector<core::Characteristics>& y,
                                                         const SvmOptions& options, const core::ProgressFn& progress) {
  if (static_cast<std::size_t>(X.rows()) != y.size())
    throw Error("CharacteristicClassifier::train", std::to_string(X.rows()) + " articles but " +
                                                       std::to_string(y.size()) + " characteristic vectors");
  CharacteristicClassifier c;
  for (int k = 0; k < core::kCharacteristicCount; ++k) {
    core::report(progress, "characteristic SVMs", static_cast<std::size_t>(k), core::kCharacteristicCount);
    std::vector<bool> yk(y.size());
    for (std::size_t i = 0; i < y.size(); ++i) yk[i] = y[i].test(static_cast<std::size_t>(k));
    SvmOptions o = options;
    o.seed = core::derive_seed(options.seed, static_cast<std::uint64_t>(k));
    c.svms_.push_back(BinarySvm::train(X, yk, o));
  }
  core::report(progress, "characteristic SVMs", core::kCharacteristicCount, core::kCharacteristicCount);
  return c;
}

CharacteristicClassifier CharacteristicClassifier::from_svms(std::vector<BinarySvm> svms) {
  if (svms.size() != static_cast<std::size_t>(core::kCharacteristicCount))
    throw Error("CharacteristicClassifier", "need " + std::to_string(core::kCharacteristicCount) + " SVMs, got " +
                                                std::to_string(svms.size()));
  for (const BinarySvm& s : svms)
    if (!s.trained() || s.dimension() != svms[0].dimension())
      throw Error("CharacteristicClassifier", "SVMs must be trained and share one dimension");
  CharacteristicClassifier c;
  c.svms_ = std::move(svms);
  return c;
}

CharacteristicPrediction CharacteristicClassifier::predict(const Eigen::VectorXd& x) const {
  if (svms_.empty()) throw Error("CharacteristicClassifier", "not trained");
  CharacteristicPrediction p;
  p.probability.resize(core::kCharacteristicCount);
  p.decision.resize(core::kCharacteristicCount);
  for (int k = 0; k < core::kCharacteristicCount; ++k) {
    const BinarySvm& s = svms_[static_cast<std::size_t>(k)];
    p.decision(k) = s.decision_value(x);
    p.present.set(static_cast<std::size_t>(k), p.decision(k) > 0);  // [Diss §3.6.1] threshold 0
    p.probability(k) = s.has_probability() ? s.probability(x) : (p.decision(k) > 0 ? 1.0 : 0.0);
  }
  return p;
}

Eigen::MatrixXd CharacteristicClassifier::predict_binary(const Eigen::MatrixXd& X) const {
  Eigen::MatrixXd out(X.rows(), core::kCharacteristicCount);
  for (int i = 0; i < X.rows(); ++i) out.row(i) = predict(X.row(i).transpose()).binary().transpose();
  return out;
}

}  // namespace clothsense::classification

#include "clothsense/classification/lying_shape_classifier.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/features/color_histogram.hpp"
#include "grouped_svm.hpp"

namespace clothsense::classification {

std::optional<std::string> LyingShapeOptions::validate() const {
  if (!(C > 0) || !std::isfinite(C)) return "C must be positive";
  if (!(gamma_factor > 0) || !std::isfinite(gamma_factor)) return "gamma_factor must be positive";
  for (double w :
       {hog_weight, profile_weight, scalar_weight, fourier_weight, gray_hog_weight, size_weight, border_weight, color_weight,
        texture_weight})
    if (!(w >= 0) || !std::isfinite(w)) return "group weights must be >= 0";
  if (!(probability_floor > 0 && probability_floor < 1)) return "probability_floor must be in (0, 1)";
  return std::nullopt;
}

namespace {

// The groups of features::lying_shape_vector, in order, for the default descriptor options.
std::vector<detail::FeatureGroup> groups(const LyingShapeOptions& o) {
  std::vector<detail::FeatureGroup> g =
      detail::silhouette_groups(o.hog_weight, o.profile_weight, o.scalar_weight, o.fourier_weight, o.gray_hog_weight);
  g.push_back({3, o.size_weight});
  g.push_back({1, o.border_weight});
  g.push_back({features::kColorHistogramSize, o.color_weight});
  g.push_back({features::kLyingTextureSize, o.texture_weight});
  return g;
}

Eigen::VectorXd input(const features::LyingShape& shape) {
  const std::vector<double> v = features::lying_shape_vector(shape);
  if (static_cast<int>(v.size()) != features::lying_shape_size())
    throw Error("lying shape classifier", "an instance has " + std::to_string(v.size()) + " shape values, expected " +
                                              std::to_string(features::lying_shape_size()));
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

/// The non-empty instances and their labels (index-aligned inputs).
template <typename Label>
std::pair<std::vector<const features::LyingShape*>, std::vector<Label>> non_empty(
    const std::vector<features::LyingShape>& instances, const std::vector<Label>& labels) {
  std::pair<std::vector<const features::LyingShape*>, std::vector<Label>> out;
  for (std::size_t i = 0; i < instances.size(); ++i)
    if (!instances[i].empty()) {
      out.first.push_back(&instances[i]);
      out.second.push_back(labels[i]);
    }
  return out;
}

Eigen::MatrixXd input_rows(const std::vector<const features::LyingShape*>& rows) {
  Eigen::MatrixXd X(static_cast<Eigen::Index>(rows.size()), features::lying_shape_size());
  for (std::size_t r = 0; r < rows.size(); ++r) X.row(static_cast<Eigen::Index>(r)) = input(*rows[r]).transpose();
  return X;
}

}  // namespace

LyingShapeClassifier LyingShapeClassifier::train(const std::vector<features::LyingShape>& instances,
                                                 const std::vector<std::string>& categories,
                                                 const LyingShapeOptions& options, const core::ProgressFn& progress) {
  if (auto e = options.validate()) throw Error("lying shape options", *e);
  if (instances.size() != categories.size()) throw Error("lying shape classifier", "categories and instances differ in count");
  const auto [rows, labels] = non_empty(instances, categories);
  if (std::set<std::string>(labels.begin(), labels.end()).size() < 2)
    throw Error("lying shape classifier", "need non-empty instances of at least two categories");
  const Eigen::MatrixXd X = input_rows(rows);
  detail::GroupedSvmOptions so;
  so.C = options.C;
  so.gamma_factor = options.gamma_factor;
  so.seed = options.seed;
  LyingShapeClassifier c;
  c.options_ = options;
  c.svm_ = std::make_shared<const detail::GroupedSvm>(
      detail::GroupedSvm::train(X, labels, groups(options), so, "lying shape classifier", "lying shape SVMs", progress));
  return c;
}

const std::vector<std::string>& LyingShapeClassifier::categories() const {
  if (!svm_) throw Error("lying shape classifier", "not trained");
  return svm_->categories();
}

std::vector<double> LyingShapeClassifier::probabilities(const features::LyingShape& instance) const {
  const std::size_t n = categories().size();
  if (instance.empty()) return std::vector<double>(n, 1.0 / static_cast<double>(n));
  return svm_->probabilities(input(instance));
}

std::vector<double> LyingShapeClassifier::article_scores(const std::vector<const features::LyingShape*>& instances) const {
  std::vector<double> score(categories().size(), 0.0);
  for (const features::LyingShape* s : instances) {
    const std::vector<double> p = probabilities(*s);
    for (std::size_t c = 0; c < score.size(); ++c) score[c] += std::log(std::max(p[c], options_.probability_floor));
  }
  return score;
}

const std::string& LyingShapeClassifier::classify(const std::vector<const features::LyingShape*>& instances) const {
  if (instances.empty()) throw Error("lying shape classifier", "an article needs at least one instance");
  const std::vector<double> s = article_scores(instances);
  return categories()[static_cast<std::size_t>(std::max_element(s.begin(), s.end()) - s.begin())];
}

// ---- Files --------------------------------------------------------------------------------------------

namespace {

constexpr const char* kOutlineModelFormat = "clothsense.lying_outline_model";
constexpr int kOutlineModelFormatVersion = 1;

/// The options' numbers as the model file names them.
const std::vector<std::pair<const char*, double LyingShapeOptions::*>>& option_fields() {
  static const std::vector<std::pair<const char*, double LyingShapeOptions::*>> f = {
      {"C", &LyingShapeOptions::C},
      {"gamma_factor", &LyingShapeOptions::gamma_factor},
      {"hog_weight", &LyingShapeOptions::hog_weight},
      {"profile_weight", &LyingShapeOptions::profile_weight},
      {"scalar_weight", &LyingShapeOptions::scalar_weight},
      {"fourier_weight", &LyingShapeOptions::fourier_weight},
      {"gray_hog_weight", &LyingShapeOptions::gray_hog_weight},
      {"size_weight", &LyingShapeOptions::size_weight},
      {"border_weight", &LyingShapeOptions::border_weight},
      {"color_weight", &LyingShapeOptions::color_weight},
      {"texture_weight", &LyingShapeOptions::texture_weight},
      {"probability_floor", &LyingShapeOptions::probability_floor}};
  return f;
}

nlohmann::json read_json_object(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(core::read_text_file(path));
  } catch (const nlohmann::json::exception& e) {
    throw Error(path, std::string("not JSON: ") + e.what());
  }
  if (!j.is_object()) throw Error(path, "not a JSON object");
  return j;
}

}  // namespace

void LyingShapeClassifier::save(const std::string& path) const {
  if (!svm_) throw Error(path, "cannot save an untrained lying outline model");
  nlohmann::json options = {{"seed", options_.seed}};
  for (const auto& [name, field] : option_fields()) options[name] = options_.*field;
  nlohmann::json j = {
      {"format", kOutlineModelFormat},
      {"format_version", kOutlineModelFormatVersion},
      {"description", "lying clothing classified by its outline (ours, not in [Diss]): one RBF SVM per category on "
                      "features::lying_shape, an article = the highest summed log-probability of its instances"},
      {"options", options},
      {"model", svm_->to_json()}};
  core::write_text_file(path, j.dump() + "\n");
}

bool LyingShapeClassifier::is_model_file(const std::string& path) {
  const nlohmann::json j = read_json_object(path);
  return j.contains("format") && j["format"] == kOutlineModelFormat;
}

LyingShapeClassifier LyingShapeClassifier::load(const std::string& path) {
  const nlohmann::json j = read_json_object(path);
  if (!j.contains("format") || j["format"] != kOutlineModelFormat) throw Error(path, "not a clothsense lying outline model");
  if (!j.contains("format_version") || j["format_version"] != kOutlineModelFormatVersion)
    throw Error(path, "unsupported lying outline model format version " + j.value("format_version", nlohmann::json()).dump() +
                          " (this build reads " + std::to_string(kOutlineModelFormatVersion) + ")");
  LyingShapeClassifier c;
  try {
    const nlohmann::json& o = j.at("options");
    for (const auto& [name, field] : option_fields()) c.options_.*field = o.at(name).get<double>();
    c.options_.seed = o.at("seed").get<std::uint64_t>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(path, std::string("malformed options: ") + e.what());
  }
  if (auto e = c.options_.validate()) throw Error(path, "options: " + *e);
  if (!j.contains("model")) throw Error(path, "no model");
  c.svm_ = std::make_shared<const detail::GroupedSvm>(
      detail::GroupedSvm::from_json(j.at("model"), features::lying_shape_size(), path));
  return c;
}

// ---- The characteristic detectors ----------------------------------------------------------------

LyingShapeOptions LyingCharacteristicDetectors::default_options() {
  LyingShapeOptions o;
  o.C = 0.5;
  o.size_weight = 1.0;
  o.color_weight = 3.0;
  o.texture_weight = 8.0;
  return o;
}

LyingCharacteristicDetectors LyingCharacteristicDetectors::train(const std::vector<features::LyingShape>& instances,
                                                                 const std::vector<core::Characteristics>& characteristics,
                                                                 const LyingShapeOptions& options,
                                                                 const core::ProgressFn& progress) {
  const std::string what = "lying characteristic detectors";
  if (auto e = options.validate()) throw Error(what, *e);
  if (instances.size() != characteristics.size()) throw Error(what, "characteristics and instances differ in count");
  const auto [rows, labels] = non_empty(instances, characteristics);
  if (rows.empty()) throw Error(what, "need at least one non-empty instance");
  const Eigen::MatrixXd X = input_rows(rows);
  auto scaling = std::make_shared<detail::GroupScaling>(detail::GroupScaling::fit(X, groups(options), what));
  const Eigen::MatrixXd Z = scaling->apply(X);
  SvmOptions so;
  so.C = options.C;
  so.gamma = options.gamma_factor / (2.0 * std::max(scaling->total_weight, 1e-12));
  so.balance_classes = true;
  so.probability = false;  // the sign of the mean decision value decides
  so.seed = options.seed;
  LyingCharacteristicDetectors d;
  d.scaling_ = std::move(scaling);
  d.training_ = std::make_shared<const Eigen::MatrixXd>(Z);
  d.gamma_ = so.gamma;
  for (int k = 0; k < core::kCharacteristicCount; ++k) {
    core::report(progress, "characteristic detectors", static_cast<std::size_t>(k), core::kCharacteristicCount);
    std::vector<bool> y;
    for (const core::Characteristics& c : labels) y.push_back(c.test(static_cast<std::size_t>(k)));
    d.svms_.push_back(BinarySvm::train(Z, y, so));
  }
  core::report(progress, "characteristic detectors", core::kCharacteristicCount, core::kCharacteristicCount);
  return d;
}

Eigen::VectorXd LyingCharacteristicDetectors::decision_values(const features::LyingShape& instance) const {
  if (!scaling_) throw Error("lying characteristic detectors", "not trained");
  if (instance.empty()) throw Error("lying characteristic detectors", "an empty instance has no decision values");
  const Eigen::VectorXd z = scaling_->apply(input(instance));
  // Every SVM's support vectors are training rows and all share γ: each row's kernel value is computed once for
  // the 27 (the same terms, in the same order, as BinarySvm::decision_value).
  const Eigen::MatrixXd& Z = *training_;
  Eigen::VectorXd kernel = Eigen::VectorXd::Constant(Z.rows(), std::nan(""));
  Eigen::VectorXd f(core::kCharacteristicCount);
  for (int k = 0; k < core::kCharacteristicCount; ++k) {
    const BinarySvm& svm = svms_[static_cast<std::size_t>(k)];
    const std::vector<int>& rows = svm.support_indices();
    double v = -svm.rho();
    for (std::size_t i = 0; i < rows.size(); ++i) {
      double& kr = kernel(rows[i]);
      if (std::isnan(kr)) kr = std::exp(-gamma_ * (Z.row(rows[i]).transpose() - z).squaredNorm());
      v += svm.coefficients()(static_cast<Eigen::Index>(i)) * kr;
    }
    f(k) = v;
  }
  return f;
}

core::Characteristics LyingCharacteristicDetectors::detect(const std::vector<const features::LyingShape*>& instances) const {
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(core::kCharacteristicCount);
  int n = 0;
  for (const features::LyingShape* s : instances)
    if (!s->empty()) {
      sum += decision_values(*s);
      ++n;
    }
  if (n == 0) throw Error("lying characteristic detectors", "an article needs at least one non-empty instance");
  core::Characteristics c;
  for (int k = 0; k < core::kCharacteristicCount; ++k) c.set(static_cast<std::size_t>(k), sum(k) > 0);
  return c;
}

}  // namespace clothsense::classification

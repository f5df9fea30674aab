#include "clothsense/classification/lcsh_model.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <string>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/json_number.hpp"
#include "clothsense/core/rng.hpp"
#include "svm_json.hpp"

namespace clothsense::classification {

namespace {

constexpr const char* kModelFormat = "clothsense.lying_model";
constexpr int kModelFormatVersion = 1;

using nlohmann::json;

}  // namespace

// ---- names -------------------------------------------------------------------------------------

const char* mean_training_name(MeanTraining m) { return m == MeanTraining::kGroundTruth ? "ground_truth" : "predicted"; }
std::optional<MeanTraining> parse_mean_training(const std::string& s) {
  if (s == "ground_truth") return MeanTraining::kGroundTruth;
  if (s == "predicted") return MeanTraining::kPredicted;
  return std::nullopt;
}
const char* selection_input_name(SelectionInput s) {
  switch (s) {
    case SelectionInput::kTrainingPredictions: return "training_predictions";
    case SelectionInput::kGroundTruth: return "ground_truth";
    case SelectionInput::kCrossValidatedPredictions: return "cross_validated_predictions";
  }
  return "?";
}
std::optional<SelectionInput> parse_selection_input(const std::string& s) {
  if (s == "training_predictions") return SelectionInput::kTrainingPredictions;
  if (s == "ground_truth") return SelectionInput::kGroundTruth;
  if (s == "cross_validated_predictions") return SelectionInput::kCrossValidatedPredictions;
  return std::nullopt;
}
const char* selection_search_name(SelectionSearch s) {
  return s == SelectionSearch::kBackwardElimination ? "backward_elimination" : "single_pass";
}
std::optional<SelectionSearch> parse_selection_search(const std::string& s) {
  if (s == "backward_elimination") return SelectionSearch::kBackwardElimination;
  if (s == "single_pass") return SelectionSearch::kSinglePass;
  return std::nullopt;
}
const char* selection_objective_name(SelectionObjective s) {
  return s == SelectionObjective::kCategoryTpr ? "category_tpr" : "mean_tpr";
}
std::optional<SelectionObjective> parse_selection_objective(const std::string& s) {
  if (s == "category_tpr") return SelectionObjective::kCategoryTpr;
  if (s == "mean_tpr") return SelectionObjective::kMeanTpr;
  return std::nullopt;
}

// ---- helpers -----------------------------------------------------------------------------------

Eigen::VectorXd to_eigen(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

Eigen::MatrixXd select_feature_columns(const Eigen::MatrixXd& article_vectors, features::FeatureSet set) {
  if (article_vectors.cols() != features::kLowLevelSize)
    throw Error("select_feature_columns", "article vectors have " + std::to_string(article_vectors.cols()) +
                                              " values, expected " + std::to_string(features::kLowLevelSize));
  const std::vector<int> cols = features::feature_indices(set);
  Eigen::MatrixXd out(article_vectors.rows(), static_cast<Eigen::Index>(cols.size()));
  for (std::size_t c = 0; c < cols.size(); ++c) out.col(static_cast<Eigen::Index>(c)) = article_vectors.col(cols[c]);
  return out;
}

SvmOptions balanced_svm_options() {
  SvmOptions s;
  s.gamma_rule = GammaRule::kInverseVariance;
  s.balance_classes = true;
  return s;
}

LcshOptions LcshOptions::diss() {
  LcshOptions o;
  o.characteristic_svm = SvmOptions{};  // libsvm's defaults [Diss §3.6.1]
  o.baseline_svm = SvmOptions{};
  return o;
}

std::optional<std::string> LcshOptions::validate() const {
  if (auto e = characteristic_svm.validate()) return "characteristic_svm: " + *e;
  if (auto e = baseline_svm.validate()) return "baseline_svm: " + *e;
  if (auto e = selection.validate()) return "selection: " + *e;
  if (selection_folds < 2) return "selection_folds must be >= 2";
  return std::nullopt;
}

// ---- training and prediction -------------------------------------------------------------------

LcshModel LcshModel::train(std::vector<std::string> categories, const Eigen::MatrixXd& article_vectors,
                           const std::vector<int>& labels, const std::vector<core::Characteristics>& characteristics,
                           const LcshOptions& options, const core::ProgressFn& progress) {
  if (auto err = options.validate()) throw Error("LcshOptions", *err);
  const int K = static_cast<int>(categories.size());
  if (K < 2) throw Error("LcshModel::train", "need at least two categories");
  if (static_cast<std::size_t>(article_vectors.rows()) != labels.size() || labels.size() != characteristics.size())
    throw Error("LcshModel::train", "need one label and one characteristic vector per article vector");
  for (int l : labels)
    if (l < 0 || l >= K) throw Error("LcshModel::train", "label " + std::to_string(l) + " out of range");

  LcshModel m;
  m.categories_ = std::move(categories);
  m.options_ = options;
  m.columns_ = features::feature_indices(options.feature_set);
  m.training_vectors_ = select_feature_columns(article_vectors, options.feature_set);
  const Eigen::MatrixXd& X = m.training_vectors_;

  // C: [Diss Fig. A.2 step 2] one SVM per characteristic.
  m.characteristics_ = CharacteristicClassifier::train(X, characteristics, options.characteristic_svm, progress);
  const Eigen::MatrixXd truth = characteristic_matrix(characteristics);
  const Eigen::MatrixXd predicted = m.characteristics_.predict_binary(X);

  // H: [Diss Fig. A.2 step 3, §3.6.3] the mean of the training articles' characteristic vectors.
  m.means_ = CategoryMeans::fit(options.mean_training == MeanTraining::kGroundTruth ? truth : predicted, labels, K);

  // S: [Diss Fig. A.2 step 4, Algorithm 1] masks searched on the training set.
  core::report(progress, "selection masks", 0, 1);
  Eigen::MatrixXd search_vectors = options.selection_input == SelectionInput::kGroundTruth ? truth : predicted;
  if (options.selection_input == SelectionInput::kCrossValidatedPredictions) {
    // Inner folds: each training article's characteristics predicted by SVMs trained without it.
    // Articles dealt round robin per category after a seeded shuffle.
    const int F = std::min(options.selection_folds, static_cast<int>(labels.size()));
    std::vector<int> order(labels.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    core::Rng rng(core::derive_seed(options.characteristic_svm.seed, 77));
    rng.shuffle(order);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return labels[static_cast<std::size_t>(a)] < labels[static_cast<std::size_t>(b)]; });
    std::vector<int> fold(labels.size());
    for (std::size_t r = 0; r < order.size(); ++r) fold[static_cast<std::size_t>(order[r])] = static_cast<int>(r % static_cast<std::size_t>(F));
    SvmOptions inner = options.characteristic_svm;
    inner.probability = false;  // only the signs are used
    for (int f = 0; f < F; ++f) {
      std::vector<int> tr, te;
      for (std::size_t i = 0; i < fold.size(); ++i) (fold[i] == f ? te : tr).push_back(static_cast<int>(i));
      if (te.empty() || tr.empty()) continue;
      Eigen::MatrixXd Xtr(static_cast<Eigen::Index>(tr.size()), X.cols());
      std::vector<core::Characteristics> ctr;
      for (std::size_t t = 0; t < tr.size(); ++t) {
        Xtr.row(static_cast<Eigen::Index>(t)) = X.row(tr[t]);
        ctr.push_back(characteristics[static_cast<std::size_t>(tr[t])]);
      }
      const CharacteristicClassifier cf = CharacteristicClassifier::train(Xtr, ctr, inner);
      for (int i : te) search_vectors.row(i) = cf.predict(X.row(i).transpose()).binary().transpose();
    }
  }
  const SelectionMaskResult sel = search_selection_masks(m.means_, search_vectors, labels, options.selection);
  m.masks_ = sel.masks;
  m.curves_ = sel.curves;
  core::report(progress, "selection masks", 1, 1);

  if (options.train_baseline) m.baseline_ = BaselineSvm::train(X, labels, K, options.baseline_svm, progress);
  return m;
}

LcshPrediction LcshModel::predict(const Eigen::VectorXd& article_vector) const {
  if (categories_.empty()) throw Error("LcshModel", "not trained");
  if (article_vector.size() != features::kLowLevelSize)
    throw Error("LcshModel::predict", "article vector has " + std::to_string(article_vector.size()) +
                                          " values, expected " + std::to_string(features::kLowLevelSize));
  Eigen::VectorXd x(static_cast<Eigen::Index>(columns_.size()));
  for (std::size_t c = 0; c < columns_.size(); ++c) x(static_cast<Eigen::Index>(c)) = article_vector(columns_[c]);
  LcshPrediction p;
  // [Diss Fig. A.3 step 1] characteristic SVMs -> binary vector; step 2 nearest (masked) mean.
  p.characteristics = characteristics_.predict(x);
  const Eigen::VectorXd c = p.characteristics.binary();
  p.distances = means_.distances(c, masks_);
  p.distances_lch = means_.distances(c);
  p.category = means_.nearest(c, masks_);
  p.category_lch = means_.nearest(c);
  if (baseline_) {
    const BaselinePrediction b = baseline_->predict(x);
    p.category_baseline = b.category;
    p.baseline_probability = b.probability;
  }
  return p;
}

LcshPrediction LcshModel::predict_instances(const std::vector<features::InstanceFeatures>& instances) const {
  if (!builder_) throw Error("LcshModel", "the model holds no feature builder, so it cannot predict from instances");
  return predict(to_eigen(builder_->article_vector(instances)));
}

// ---- file --------------------------------------------------------------------------------------

namespace {

json lcsh_options_to_json(const LcshOptions& o) {
  return {{"feature_set", features::feature_set_name(o.feature_set)},
          {"characteristic_svm", detail::svm_options_to_json(o.characteristic_svm)},
          {"baseline_svm", detail::svm_options_to_json(o.baseline_svm)},
          {"train_baseline", o.train_baseline},
          {"mean_training", mean_training_name(o.mean_training)},
          {"selection_input", selection_input_name(o.selection_input)},
          {"selection_search", selection_search_name(o.selection.search)},
          {"selection_objective", selection_objective_name(o.selection.objective)},
          {"selection_folds", o.selection_folds},
          {"selection_order", o.selection.order == SelectionOrder::kSequential ? "sequential" : "independent"}};
}

template <typename T>
T parsed(const std::optional<T>& v, const std::string& where, const std::string& what, const std::string& name) {
  if (!v) throw Error(where, "unknown " + what + " '" + name + "'");
  return *v;
}

LcshOptions lcsh_options_from_json(const json& j, const std::string& where) {
  LcshOptions o;
  const std::string fs = j.at("feature_set").get<std::string>();
  o.feature_set = parsed(features::parse_feature_set(fs), where, "feature set", fs);
  o.characteristic_svm = detail::svm_options_from_json(j.at("characteristic_svm"), where);
  o.baseline_svm = detail::svm_options_from_json(j.at("baseline_svm"), where);
  o.train_baseline = j.at("train_baseline").get<bool>();
  const std::string mt = j.at("mean_training").get<std::string>();
  o.mean_training = parsed(parse_mean_training(mt), where, "mean training", mt);
  const std::string si = j.at("selection_input").get<std::string>();
  o.selection_input = parsed(parse_selection_input(si), where, "selection input", si);
  const std::string ss = j.at("selection_search").get<std::string>();
  o.selection.search = parsed(parse_selection_search(ss), where, "selection search", ss);
  const std::string so = j.at("selection_objective").get<std::string>();
  o.selection.objective = parsed(parse_selection_objective(so), where, "selection objective", so);
  o.selection_folds = core::json_integer<int>(j.at("selection_folds"), where, "options.selection_folds");
  const std::string sr = j.at("selection_order").get<std::string>();
  if (sr != "sequential" && sr != "independent") throw Error(where, "unknown selection order '" + sr + "'");
  o.selection.order = sr == "sequential" ? SelectionOrder::kSequential : SelectionOrder::kIndependent;
  return o;
}

}  // namespace

void LcshModel::save(const std::string& path) const {
  if (categories_.empty()) throw Error(path, "cannot save an untrained lying model");
  json j;
  j["format"] = kModelFormat;
  j["format_version"] = kModelFormatVersion;
  j["description"] =
      "L-C-S-H lying clothing classifier [Diss 3.3.2-3.6]: characteristic SVMs on low-level features, category "
      "mean characteristic vectors, per-category selection masks; plus the one-versus-all SVM baseline";
  j["categories"] = categories_;
  j["characteristics"] = core::characteristic_names();
  j["feature_dimension"] = features::kLowLevelSize;
  j["options"] = lcsh_options_to_json(options_);
  j["training_vectors"] = detail::matrix_to_json(training_vectors_);
  json svms = json::array();
  for (const BinarySvm& s : characteristics_.svms()) svms.push_back(detail::svm_to_json(s, true));
  j["characteristic_svms"] = std::move(svms);
  std::vector<bool> present = means_.present_categories();
  j["category_means"] = {{"means", detail::matrix_to_json(means_.means())}, {"present", present}};
  j["selection_masks"] = detail::matrix_to_json(masks_);
  json curves = json::array();
  for (const SelectionCurve& c : curves_)
    curves.push_back({{"order", c.order}, {"score", c.score}, {"chosen_steps", c.chosen_steps}, {"removed", c.removed}});
  j["selection_curves"] = std::move(curves);
  if (baseline_) {
    json b = json::array();
    for (std::size_t w = 0; w < baseline_->svms().size(); ++w)
      b.push_back(baseline_->present(static_cast<int>(w)) ? detail::svm_to_json(baseline_->svms()[w], true) : json(nullptr));
    j["baseline_svms"] = std::move(b);
  } else {
    j["baseline_svms"] = nullptr;
  }
  j["feature_builder"] = builder_ ? json::parse(builder_->to_text()) : json(nullptr);
  core::write_text_file(path, j.dump() + "\n");
}

LcshModel LcshModel::load(const std::string& path) {
  json j;
  try {
    j = json::parse(core::read_text_file(path));
  } catch (const json::exception& e) {
    throw Error(path, std::string("not JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != kModelFormat)
    throw Error(path, "not a clothsense lying model");
  if (!j.contains("format_version") || j["format_version"] != kModelFormatVersion)
    throw Error(path, "unsupported lying model format version " + j.value("format_version", json()).dump() +
                          " (this build reads " + std::to_string(kModelFormatVersion) + ")");
  try {
    LcshModel m;
    m.categories_ = j.at("categories").get<std::vector<std::string>>();
    const auto names = j.at("characteristics").get<std::vector<std::string>>();
    const auto& ours = core::characteristic_names();
    if (names.size() != ours.size() || !std::equal(names.begin(), names.end(), ours.begin()))
      throw Error(path, "the model's characteristics differ from this build's Table 3.2 list");
    if (core::json_integer<int>(j.at("feature_dimension"), path, "feature_dimension") != features::kLowLevelSize)
      throw Error(path, "the model's feature dimension differs from this build's");
    m.options_ = lcsh_options_from_json(j.at("options"), path);
    m.columns_ = features::feature_indices(m.options_.feature_set);
    m.training_vectors_ = detail::matrix_from_json(j.at("training_vectors"), path);
    if (m.training_vectors_.cols() != static_cast<Eigen::Index>(m.columns_.size()))
      throw Error(path, "training vectors do not match the feature set");
    std::vector<BinarySvm> svms;
    for (const json& s : j.at("characteristic_svms")) svms.push_back(detail::svm_from_json(s, &m.training_vectors_, path));
    m.characteristics_ = CharacteristicClassifier::from_svms(std::move(svms));
    const std::vector<bool> present = j.at("category_means").at("present").get<std::vector<bool>>();
    m.means_ = CategoryMeans::from_means(detail::matrix_from_json(j.at("category_means").at("means"), path), present);
    const int K = static_cast<int>(m.categories_.size());
    if (m.means_.num_categories() != K || m.means_.dimension() != core::kCharacteristicCount)
      throw Error(path, "category means do not match the categories");
    m.masks_ = detail::matrix_from_json(j.at("selection_masks"), path);
    if (m.masks_.rows() != K || m.masks_.cols() != core::kCharacteristicCount)
      throw Error(path, "selection masks do not match the categories");
    for (const json& c : j.at("selection_curves")) {
      SelectionCurve sc;
      sc.order = core::json_integers<int>(c.at("order"), path, "selection_curves.order");
      sc.score = c.at("score").get<std::vector<double>>();
      sc.chosen_steps = core::json_integer<int>(c.at("chosen_steps"), path, "selection_curves.chosen_steps");
      sc.removed = core::json_integer<int>(c.at("removed"), path, "selection_curves.removed");
      m.curves_.push_back(std::move(sc));
    }
    if (!j.at("baseline_svms").is_null()) {
      std::vector<BinarySvm> b;
      std::vector<bool> bp;
      for (const json& s : j.at("baseline_svms")) {
        bp.push_back(!s.is_null());
        b.push_back(s.is_null() ? BinarySvm() : detail::svm_from_json(s, &m.training_vectors_, path));
      }
      if (static_cast<int>(b.size()) != K) throw Error(path, "baseline SVMs do not match the categories");
      m.baseline_ = BaselineSvm::from_svms(std::move(b), std::move(bp));
    }
    if (!j.at("feature_builder").is_null()) {
      try {
        m.builder_ = features::ArticleFeatureBuilder::from_text(j.at("feature_builder").dump());
      } catch (const Error& e) {
        throw Error(path, e.what());
      }
    }
    return m;
  } catch (const json::exception& e) {
    throw Error(path, std::string("malformed lying model: ") + e.what());
  }
}

}  // namespace clothsense::classification

#include "clothsense/classification/svm.hpp"

#include <libsvm/svm.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <sstream>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/json_number.hpp"
#include "clothsense/core/rng.hpp"
#include "svm_json.hpp"

namespace clothsense::classification {

namespace {

constexpr const char* kSvmFormat = "clothsense.svm";
constexpr int kSvmFormatVersion = 1;

void quiet_print(const char*) {}

/// libsvm's problem for a subset of rows: sparse nodes (zeros left out, as libsvm's own format
/// does; the RBF kernel treats a missing index as 0), labels +1 / -1.
struct LibsvmProblem {
  std::vector<std::vector<svm_node>> nodes;
  std::vector<svm_node*> rows;
  std::vector<double> labels;
  svm_problem problem{};

  LibsvmProblem(const Eigen::MatrixXd& X, const std::vector<bool>& y, const std::vector<int>& subset) {
    nodes.resize(subset.size());
    rows.resize(subset.size());
    labels.resize(subset.size());
    for (std::size_t r = 0; r < subset.size(); ++r) {
      const int i = subset[r];
      auto& n = nodes[r];
      for (int c = 0; c < X.cols(); ++c)
        if (X(i, c) != 0.0) n.push_back(svm_node{c + 1, X(i, c)});
      n.push_back(svm_node{-1, 0.0});
      rows[r] = n.data();
      labels[r] = y[static_cast<std::size_t>(i)] ? 1.0 : -1.0;
    }
    problem.l = static_cast<int>(subset.size());
    problem.y = labels.data();
    problem.x = rows.data();
  }
};

struct ModelDeleter {
  void operator()(svm_model* m) const { svm_free_and_destroy_model(&m); }
};

/// One libsvm training run on `subset`; returns the model as our plain data.
BinarySvm train_once(const Eigen::MatrixXd& X, const std::vector<bool>& y, const std::vector<int>& subset,
                     double C, double gamma, double positive_weight, const SvmOptions& o) {
  int pos = 0;
  for (int i : subset) pos += y[static_cast<std::size_t>(i)] ? 1 : 0;
  const int neg = static_cast<int>(subset.size()) - pos;
  SvmTrainingSummary summary;
  summary.positives = pos;
  summary.negatives = neg;
  summary.C = C;
  summary.gamma = gamma;
  const int d = static_cast<int>(X.cols());
  if (pos == 0 || neg == 0) {
    // One class: f(x) = +1 or -1 everywhere (libsvm would do the same with a warning).
    summary.constant = true;
    return BinarySvm::from_parts(d, Eigen::MatrixXd(0, d), Eigen::VectorXd(0), {}, pos > 0 ? -1.0 : 1.0, gamma,
                                 std::nullopt, summary);
  }
  LibsvmProblem prob(X, y, subset);
  svm_parameter param{};
  param.svm_type = C_SVC;
  param.kernel_type = RBF;
  param.degree = 3;
  param.gamma = gamma;
  param.coef0 = 0;
  param.cache_size = o.cache_mb;
  param.eps = o.eps;
  param.C = C;
  int weight_label[2] = {1, -1};
  double weight[2] = {positive_weight, 1.0};
  param.nr_weight = 2;
  param.weight_label = weight_label;
  param.weight = weight;
  param.nu = 0.5;
  param.p = 0.1;
  param.shrinking = 1;
  param.probability = 0;  // our own Platt fit (seeded folds instead of libsvm's rand())
  if (const char* err = svm_check_parameter(&prob.problem, &param)) throw Error("svm", std::string("libsvm: ") + err);
  svm_set_print_string_function(&quiet_print);
  std::unique_ptr<svm_model, ModelDeleter> model(svm_train(&prob.problem, &param));
  if (!model) throw Error("svm", "libsvm training failed");

  const int l = svm_get_nr_sv(model.get());
  int labels[2] = {0, 0};
  svm_get_labels(model.get(), labels);
  // libsvm's decision value is positive for labels[0]; we want positive for +1.
  const double sign = labels[0] == 1 ? 1.0 : -1.0;
  std::vector<int> sv_idx(static_cast<std::size_t>(l));
  svm_get_sv_indices(model.get(), sv_idx.data());
  Eigen::MatrixXd sv(l, d);
  Eigen::VectorXd coef(l);
  std::vector<int> sv_rows(static_cast<std::size_t>(l));
  for (int k = 0; k < l; ++k) {
    const int row = subset[static_cast<std::size_t>(sv_idx[static_cast<std::size_t>(k)] - 1)];  // 1-based
    sv_rows[static_cast<std::size_t>(k)] = row;
    sv.row(k) = X.row(row);
    coef(k) = sign * model->sv_coef[0][k];
  }
  summary.support_vectors = l;
  return BinarySvm::from_parts(d, std::move(sv), std::move(coef), std::move(sv_rows), sign * model->rho[0], gamma,
                               std::nullopt, summary);
}

/// Stratified folds over `subset`: positives and negatives shuffled apart and dealt round robin.
std::vector<int> stratified_folds(const std::vector<bool>& y, const std::vector<int>& subset, int folds,
                                  core::Rng& rng) {
  std::vector<int> pos, neg;
  for (std::size_t r = 0; r < subset.size(); ++r) (y[static_cast<std::size_t>(subset[r])] ? pos : neg).push_back(static_cast<int>(r));
  rng.shuffle(pos);
  rng.shuffle(neg);
  std::vector<int> fold(subset.size(), 0);
  int next = 0;
  for (int r : pos) fold[static_cast<std::size_t>(r)] = next++ % folds;
  for (int r : neg) fold[static_cast<std::size_t>(r)] = next++ % folds;
  return fold;
}

/// Decision values of every sample of `subset` from models trained without its fold.
std::vector<double> cross_validated_decisions(const Eigen::MatrixXd& X, const std::vector<bool>& y,
                                              const std::vector<int>& subset, const std::vector<int>& fold, int folds,
                                              double C, double gamma, double positive_weight, const SvmOptions& o) {
  std::vector<double> dec(subset.size(), 0.0);
  for (int f = 0; f < folds; ++f) {
    std::vector<int> train, test;
    for (std::size_t r = 0; r < subset.size(); ++r) (fold[r] == f ? test : train).push_back(static_cast<int>(r));
    if (test.empty()) continue;
    std::vector<int> train_rows;
    for (int r : train) train_rows.push_back(subset[static_cast<std::size_t>(r)]);
    const BinarySvm m = train_once(X, y, train_rows, C, gamma, positive_weight, o);
    for (int r : test) dec[static_cast<std::size_t>(r)] = m.decision_value(X.row(subset[static_cast<std::size_t>(r)]).transpose());
  }
  return dec;
}

double balanced_accuracy(const std::vector<double>& dec, const std::vector<bool>& y, const std::vector<int>& subset) {
  int tp = 0, p = 0, tn = 0, n = 0;
  for (std::size_t r = 0; r < subset.size(); ++r) {
    const bool t = y[static_cast<std::size_t>(subset[r])];
    (t ? p : n) += 1;
    if (t && dec[r] > 0) ++tp;
    if (!t && dec[r] <= 0) ++tn;
  }
  const double tpr = p > 0 ? static_cast<double>(tp) / p : 1.0;
  const double tnr = n > 0 ? static_cast<double>(tn) / n : 1.0;
  return 0.5 * (tpr + tnr);
}

double sigmoid_predict(double f, double A, double B) {
  const double fApB = f * A + B;
  // 1 / (1 + exp(fApB)), written to avoid overflow.
  return fApB >= 0 ? std::exp(-fApB) / (1.0 + std::exp(-fApB)) : 1.0 / (1.0 + std::exp(fApB));
}

}  // namespace

std::optional<std::string> SvmOptions::validate() const {
  if (!(C > 0)) return "C must be > 0";
  if (!(gamma >= 0)) return "gamma must be >= 0 (0 = from gamma_rule)";
  if (!(positive_weight > 0)) return "positive_weight must be > 0";
  if (probability && probability_folds < 2) return "probability_folds must be >= 2";
  if (!(eps > 0)) return "eps must be > 0";
  if (!(cache_mb > 0)) return "cache_mb must be > 0";
  if (grid_search) {
    if (grid_log2_C.empty() || grid_log2_gamma_factor.empty()) return "grid search needs C and gamma values";
    if (grid_folds < 2) return "grid_folds must be >= 2";
  }
  return std::nullopt;
}

std::pair<double, double> fit_platt_sigmoid(const std::vector<double>& dec, const std::vector<bool>& y) {
  // [Lin07] Algorithm 1 (the pseudo-code libsvm's sigmoid_train follows), with Platt's regularised targets.
  if (dec.size() != y.size() || dec.empty()) throw Error("fit_platt_sigmoid", "need as many labels as decision values, > 0");
  double prior1 = 0, prior0 = 0;
  for (bool t : y) (t ? prior1 : prior0) += 1;
  constexpr int kMaxIter = 100;
  constexpr double kMinStep = 1e-10, kSigma = 1e-12, kEps = 1e-5;
  const double hi = (prior1 + 1.0) / (prior1 + 2.0), lo = 1.0 / (prior0 + 2.0);
  const std::size_t n = dec.size();
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = y[i] ? hi : lo;
  double A = 0.0, B = std::log((prior0 + 1.0) / (prior1 + 1.0));
  auto objective = [&](double a, double b) {
    double f = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double fApB = dec[i] * a + b;
      f += fApB >= 0 ? t[i] * fApB + std::log1p(std::exp(-fApB)) : (t[i] - 1) * fApB + std::log1p(std::exp(fApB));
    }
    return f;
  };
  double fval = objective(A, B);
  for (int iter = 0; iter < kMaxIter; ++iter) {
    double h11 = kSigma, h22 = kSigma, h21 = 0, g1 = 0, g2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double fApB = dec[i] * A + B;
      double p, q;
      if (fApB >= 0) {
        p = std::exp(-fApB) / (1.0 + std::exp(-fApB));
        q = 1.0 / (1.0 + std::exp(-fApB));
      } else {
        p = 1.0 / (1.0 + std::exp(fApB));
        q = std::exp(fApB) / (1.0 + std::exp(fApB));
      }
      const double d2 = p * q;
      h11 += dec[i] * dec[i] * d2;
      h22 += d2;
      h21 += dec[i] * d2;
      const double d1 = t[i] - p;
      g1 += dec[i] * d1;
      g2 += d1;
    }
    if (std::abs(g1) < kEps && std::abs(g2) < kEps) break;
    const double det = h11 * h22 - h21 * h21;
    const double dA = -(h22 * g1 - h21 * g2) / det;
    const double dB = -(-h21 * g1 + h11 * g2) / det;
    const double gd = g1 * dA + g2 * dB;
    double step = 1.0;
    while (step >= kMinStep) {
      const double nA = A + step * dA, nB = B + step * dB;
      const double nf = objective(nA, nB);
      if (nf < fval + 1e-4 * step * gd) {
        A = nA;
        B = nB;
        fval = nf;
        break;
      }
      step /= 2.0;
    }
    if (step < kMinStep) break;  // line search failed: keep the last (A, B)
  }
  return {A, B};
}

BinarySvm BinarySvm::train(const Eigen::MatrixXd& X, const std::vector<bool>& y, const SvmOptions& o) {
  if (auto err = o.validate()) throw Error("SvmOptions", *err);
  if (X.rows() == 0 || X.cols() == 0) throw Error("BinarySvm::train", "no training samples");
  if (static_cast<std::size_t>(X.rows()) != y.size())
    throw Error("BinarySvm::train", std::to_string(X.rows()) + " samples but " + std::to_string(y.size()) + " labels");
  if (!X.allFinite()) throw Error("BinarySvm::train", "a feature value is not finite");
  const int d = static_cast<int>(X.cols());

  double gamma = o.gamma;
  if (gamma == 0.0) {
    if (o.gamma_rule == GammaRule::kInverseDimension) {
      gamma = 1.0 / d;  // libsvm default -g 1/num_features
    } else {
      const double mean = X.mean();
      const double var = (X.array() - mean).square().mean();
      gamma = var > 0 ? 1.0 / (d * var) : 1.0 / d;
    }
  }
  std::vector<int> all(static_cast<std::size_t>(X.rows()));
  std::iota(all.begin(), all.end(), 0);
  int pos = 0;
  for (bool t : y) pos += t ? 1 : 0;
  const int neg = static_cast<int>(y.size()) - pos;
  double positive_weight = o.positive_weight;
  if (o.balance_classes && pos > 0 && neg > 0) positive_weight = static_cast<double>(neg) / pos;

  core::Rng rng(o.seed);
  double C = o.C;
  double grid_score = -1;
  if (o.grid_search && pos >= 2 && neg >= 2) {
    const int folds = std::min({o.grid_folds, pos, neg});
    const std::vector<int> fold = stratified_folds(y, all, folds, rng);
    // The grid is centred on the unit-free 1 / (d var) whatever gamma_rule says, so that one grid
    // fits features in any range (the 0..100 blocks of [Diss §3.3.4.4] included).
    const double var = (X.array() - X.mean()).square().mean();
    const double base_gamma = o.gamma > 0 ? o.gamma : (var > 0 ? 1.0 / (d * var) : 1.0 / d);
    for (double lc : o.grid_log2_C)
      for (double lg : o.grid_log2_gamma_factor) {
        const double c = std::exp2(lc), g = base_gamma * std::exp2(lg);
        const double s = balanced_accuracy(cross_validated_decisions(X, y, all, fold, folds, c, g, positive_weight, o), y, all);
        if (s > grid_score) {  // strict: ties keep the earlier (smaller C, smaller gamma)
          grid_score = s;
          C = c;
          gamma = g;
        }
      }
  }
  BinarySvm m = train_once(X, y, all, C, gamma, positive_weight, o);
  m.summary_.grid_score = grid_score;
  if (o.probability && !m.summary_.constant) {
    // libsvm -b 1: Platt's sigmoid on decision values of an inner cross-validation.
    const int folds = std::min(o.probability_folds, static_cast<int>(X.rows()));
    const std::vector<int> fold = stratified_folds(y, all, folds, rng);
    const std::vector<double> dec = cross_validated_decisions(X, y, all, fold, folds, C, gamma, positive_weight, o);
    const auto [A, B] = fit_platt_sigmoid(dec, y);
    m.has_probability_ = true;
    m.prob_A_ = A;
    m.prob_B_ = B;
  }
  return m;
}

double BinarySvm::decision_value(const Eigen::VectorXd& x) const {
  if (!trained()) throw Error("BinarySvm", "model is not trained");
  if (x.size() != dimension_)
    throw Error("BinarySvm", "feature vector has " + std::to_string(x.size()) + " values, model expects " +
                                 std::to_string(dimension_));
  double f = -rho_;
  for (int i = 0; i < sv_.rows(); ++i) f += coef_(i) * std::exp(-gamma_ * (sv_.row(i).transpose() - x).squaredNorm());
  return f;
}

double BinarySvm::probability(const Eigen::VectorXd& x) const {
  const double f = decision_value(x);
  if (!has_probability_) return f > 0 ? 1.0 : 0.0;
  return sigmoid_predict(f, prob_A_, prob_B_);
}

BinarySvm BinarySvm::from_parts(int dimension, Eigen::MatrixXd support_vectors, Eigen::VectorXd coefficients,
                                std::vector<int> support_indices, double rho, double gamma,
                                std::optional<std::pair<double, double>> sigmoid_AB, SvmTrainingSummary summary) {
  if (dimension <= 0) throw Error("BinarySvm", "dimension must be > 0");
  if (support_vectors.cols() != dimension && support_vectors.rows() > 0)
    throw Error("BinarySvm", "support vectors have " + std::to_string(support_vectors.cols()) + " columns, expected " +
                                 std::to_string(dimension));
  if (coefficients.size() != support_vectors.rows())
    throw Error("BinarySvm", "coefficient count does not match the support vector count");
  if (!support_indices.empty() && static_cast<Eigen::Index>(support_indices.size()) != support_vectors.rows())
    throw Error("BinarySvm", "support index count does not match the support vector count");
  if (!(gamma > 0) || !std::isfinite(rho)) throw Error("BinarySvm", "gamma must be > 0 and rho finite");
  BinarySvm m;
  m.dimension_ = dimension;
  m.sv_ = std::move(support_vectors);
  if (m.sv_.rows() == 0) m.sv_.resize(0, dimension);
  m.coef_ = std::move(coefficients);
  m.sv_index_ = std::move(support_indices);
  m.rho_ = rho;
  m.gamma_ = gamma;
  if (sigmoid_AB) {
    m.has_probability_ = true;
    m.prob_A_ = sigmoid_AB->first;
    m.prob_B_ = sigmoid_AB->second;
  }
  m.summary_ = summary;
  m.summary_.support_vectors = static_cast<int>(m.sv_.rows());
  return m;
}

// ---- JSON --------------------------------------------------------------------------------------

namespace detail {

using nlohmann::json;

json matrix_to_json(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (int r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(std::move(row));
  }
  return json{{"rows", m.rows()}, {"cols", m.cols()}, {"data", std::move(rows)}};
}

Eigen::MatrixXd matrix_from_json(const json& j, const std::string& where) {
  try {
    const auto rows = core::json_integer<Eigen::Index>(j.at("rows"), where, "rows"),
               cols = core::json_integer<Eigen::Index>(j.at("cols"), where, "cols");
    const json& data = j.at("data");
    if (rows < 0 || cols < 0 || static_cast<Eigen::Index>(data.size()) != rows)
      throw Error(where, "matrix size does not match its data");
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index r = 0; r < rows; ++r) {
      const json& row = data.at(static_cast<std::size_t>(r));
      if (static_cast<Eigen::Index>(row.size()) != cols) throw Error(where, "matrix row " + std::to_string(r) + " has the wrong length");
      for (Eigen::Index c = 0; c < cols; ++c) m(r, c) = row.at(static_cast<std::size_t>(c)).get<double>();
    }
    return m;
  } catch (const json::exception& e) {
    throw Error(where, std::string("malformed matrix: ") + e.what());
  }
}

json vector_to_json(const Eigen::VectorXd& v) {
  json a = json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

Eigen::VectorXd vector_from_json(const json& j, const std::string& where) {
  try {
    Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
    for (std::size_t i = 0; i < j.size(); ++i) v(static_cast<Eigen::Index>(i)) = j.at(i).get<double>();
    return v;
  } catch (const json::exception& e) {
    throw Error(where, std::string("malformed vector: ") + e.what());
  }
}

json svm_to_json(const BinarySvm& svm, bool as_indices) {
  const SvmTrainingSummary& s = svm.summary();
  json j = {{"dimension", svm.dimension()},
            {"rho", svm.rho()},
            {"gamma", svm.gamma()},
            {"coefficients", vector_to_json(svm.coefficients())},
            {"summary",
             {{"positives", s.positives},
              {"negatives", s.negatives},
              {"C", s.C},
              {"gamma", s.gamma},
              {"grid_score", s.grid_score},
              {"constant", s.constant}}}};
  if (svm.has_probability()) j["sigmoid"] = {{"A", svm.sigmoid_A()}, {"B", svm.sigmoid_B()}};
  if (as_indices) {
    if (static_cast<Eigen::Index>(svm.support_indices().size()) != svm.support_vectors().rows())
      throw Error("svm_to_json", "model has no support indices to write");
    j["support_indices"] = svm.support_indices();
  } else {
    j["support_vectors"] = matrix_to_json(svm.support_vectors());
  }
  return j;
}

BinarySvm svm_from_json(const json& j, const Eigen::MatrixXd* training_rows, const std::string& where) {
  try {
    const int d = core::json_integer<int>(j.at("dimension"), where, "dimension");
    if (d < 0) throw Error(where, "SVM dimension must be >= 0, got " + std::to_string(d));
    Eigen::VectorXd coef = vector_from_json(j.at("coefficients"), where);
    Eigen::MatrixXd sv;
    std::vector<int> idx;
    if (j.contains("support_indices")) {
      if (!training_rows) throw Error(where, "support vectors are indices but no training matrix was given");
      idx = core::json_integers<int>(j.at("support_indices"), where, "support_indices");
      if (training_rows->cols() != d) throw Error(where, "training matrix width does not match the model dimension");
      sv.resize(static_cast<Eigen::Index>(idx.size()), d);
      for (std::size_t k = 0; k < idx.size(); ++k) {
        if (idx[k] < 0 || idx[k] >= training_rows->rows()) throw Error(where, "support index out of range");
        sv.row(static_cast<Eigen::Index>(k)) = training_rows->row(idx[k]);
      }
    } else {
      sv = matrix_from_json(j.at("support_vectors"), where);
      if (sv.rows() == 0) sv.resize(0, d);
    }
    std::optional<std::pair<double, double>> ab;
    if (j.contains("sigmoid")) ab = std::make_pair(j["sigmoid"].at("A").get<double>(), j["sigmoid"].at("B").get<double>());
    SvmTrainingSummary s;
    const json& js = j.at("summary");
    s.positives = core::json_integer<int>(js.at("positives"), where, "summary.positives");
    s.negatives = core::json_integer<int>(js.at("negatives"), where, "summary.negatives");
    s.C = js.at("C").get<double>();
    s.gamma = js.at("gamma").get<double>();
    s.grid_score = js.at("grid_score").get<double>();
    s.constant = js.at("constant").get<bool>();
    return BinarySvm::from_parts(d, std::move(sv), std::move(coef), std::move(idx), j.at("rho").get<double>(),
                                 j.at("gamma").get<double>(), ab, s);
  } catch (const json::exception& e) {
    throw Error(where, std::string("malformed SVM: ") + e.what());
  }
}

json svm_options_to_json(const SvmOptions& o) {
  return {{"C", o.C},
          {"gamma", o.gamma},
          {"gamma_rule", o.gamma_rule == GammaRule::kInverseDimension ? "inverse_dimension" : "inverse_variance"},
          {"positive_weight", o.positive_weight},
          {"balance_classes", o.balance_classes},
          {"probability", o.probability},
          {"probability_folds", o.probability_folds},
          {"eps", o.eps},
          {"cache_mb", o.cache_mb},
          {"grid_search", o.grid_search},
          {"grid_log2_C", o.grid_log2_C},
          {"grid_log2_gamma_factor", o.grid_log2_gamma_factor},
          {"grid_folds", o.grid_folds},
          {"seed", o.seed}};
}

SvmOptions svm_options_from_json(const json& j, const std::string& where) {
  try {
    SvmOptions o;
    o.C = j.at("C").get<double>();
    o.gamma = j.at("gamma").get<double>();
    const std::string rule = j.at("gamma_rule").get<std::string>();
    if (rule == "inverse_dimension") o.gamma_rule = GammaRule::kInverseDimension;
    else if (rule == "inverse_variance") o.gamma_rule = GammaRule::kInverseVariance;
    else throw Error(where, "unknown gamma_rule '" + rule + "'");
    o.positive_weight = j.at("positive_weight").get<double>();
    o.balance_classes = j.at("balance_classes").get<bool>();
    o.probability = j.at("probability").get<bool>();
    o.probability_folds = core::json_integer<int>(j.at("probability_folds"), where, "probability_folds");
    o.eps = j.at("eps").get<double>();
    o.cache_mb = j.at("cache_mb").get<double>();
    o.grid_search = j.at("grid_search").get<bool>();
    o.grid_log2_C = j.at("grid_log2_C").get<std::vector<double>>();
    o.grid_log2_gamma_factor = j.at("grid_log2_gamma_factor").get<std::vector<double>>();
    o.grid_folds = core::json_integer<int>(j.at("grid_folds"), where, "grid_folds");
    o.seed = core::json_integer<std::uint64_t>(j.at("seed"), where, "seed");
    if (auto err = o.validate()) throw Error(where, *err);
    return o;
  } catch (const json::exception& e) {
    throw Error(where, std::string("malformed SVM options: ") + e.what());
  }
}

}  // namespace detail

void save_svm(const std::string& path, const BinarySvm& svm) {
  if (!svm.trained()) throw Error(path, "cannot save an untrained SVM");
  nlohmann::json j = {{"format", kSvmFormat}, {"format_version", kSvmFormatVersion},
                      {"model", detail::svm_to_json(svm, false)}};
  core::write_text_file(path, j.dump());
}

BinarySvm load_svm(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(core::read_text_file(path));
  } catch (const nlohmann::json::exception& e) {
    throw Error(path, std::string("not JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != kSvmFormat)
    throw Error(path, "not a clothsense SVM file");
  if (!j.contains("format_version") || j["format_version"] != kSvmFormatVersion)
    throw Error(path, "unsupported SVM format version " + j.value("format_version", nlohmann::json()).dump());
  if (!j.contains("model")) throw Error(path, "SVM file has no \"model\"");
  return detail::svm_from_json(j["model"], nullptr, path);
}

}  // namespace clothsense::classification

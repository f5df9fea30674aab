#pragma once
/// \file svm.hpp
/// A two-class RBF support vector machine (C-SVC) with probability outputs, trained by libsvm
/// [Chang01] and evaluated by our own code, so models are plain data we can save inside one file.
///
/// [Diss §3.3.2.3] uses libSVM for every two-class problem (characteristic present or absent,
/// one category against all others [Diss §3.6.2]) with a radial basis function kernel
/// [Diss §3.6], and gives no values for C or gamma: the defaults here are libsvm's own
/// (`-c 1 -g 1/num_features`). A grid search over (C, gamma) by inner cross-validation is an
/// option beside them (off by default, an addition of ours).
///
/// Decision function (libsvm's, for support vectors x_i with coefficients alpha_i y_i):
///   f(x) = sum_i alpha_i y_i exp(-gamma ||x_i - x||^2) - rho,   f(x) > 0  <=>  positive class.
/// Probability (Platt scaling as libsvm's `-b 1`, fitted on inner cross-validation decision values
/// by the Newton method of [Lin07]):  P(positive | x) = 1 / (1 + exp(A f(x) + B)).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace clothsense::classification {

/// How the base gamma is chosen before any grid search.
enum class GammaRule {
  kInverseDimension,  ///< gamma = 1 / num_features (libsvm's default; what [Diss] ran, having named no value)
  kInverseVariance,   ///< gamma = 1 / (num_features * variance of all training values) (ours: unit-free)
};

struct SvmOptions {
  double C = 1.0;                                    ///< soft-margin cost (libsvm default -c 1)
  double gamma = 0.0;                                ///< RBF width [1/feature units^2]; 0 = from gamma_rule
  GammaRule gamma_rule = GammaRule::kInverseDimension;
  double positive_weight = 1.0;                      ///< C of the positive class = C * positive_weight (libsvm -w1)
  bool balance_classes = false;                      ///< ours: C_+ / C_- = n_- / n_+ (overrides positive_weight)
  bool probability = true;                           ///< fit Platt's sigmoid (libsvm -b 1)
  int probability_folds = 5;                         ///< inner folds for the sigmoid (libsvm uses 5)
  double eps = 1e-3;                                 ///< libsvm stopping tolerance (-e)
  double cache_mb = 64;                              ///< libsvm kernel cache (-m)

  bool grid_search = false;                          ///< ours: choose C and gamma by inner cross-validation
  std::vector<double> grid_log2_C = {-1, 1, 3, 5, 7, 9, 11};       ///< C = 2^v
  /// gamma = base * 2^v, base = `gamma` when set, else 1 / (num_features * variance of the training
  /// values) (unit-free, so one grid fits any feature range)
  std::vector<double> grid_log2_gamma_factor = {-4, -2, 0, 2, 4};
  int grid_folds = 3;                                ///< inner folds; the score is balanced accuracy

  std::uint64_t seed = 1;                            ///< inner fold shuffles (probability, grid)

  std::optional<std::string> validate() const;       ///< nullopt = valid
};

/// What training chose and saw.
struct SvmTrainingSummary {
  int positives = 0, negatives = 0;
  int support_vectors = 0;
  double C = 0, gamma = 0;
  double grid_score = -1;  ///< inner-CV balanced accuracy of the chosen (C, gamma); -1 without a grid search
  bool constant = false;   ///< training data held one class only: the model always answers it
};

class BinarySvm {
 public:
  BinarySvm() = default;

  /// Trains on the rows of `X` (samples × features) with labels `y` (true = positive class).
  /// One class only gives a constant model (summary().constant). Throws clothsense::Error on
  /// invalid options, no samples, a size mismatch or a non-finite value.
  static BinarySvm train(const Eigen::MatrixXd& X, const std::vector<bool>& y, const SvmOptions& options);

  /// f(x) above; > 0 means positive. Throws clothsense::Error on a dimension mismatch.
  double decision_value(const Eigen::VectorXd& x) const;
  bool predict(const Eigen::VectorXd& x) const { return decision_value(x) > 0; }
  /// P(positive | x) by the fitted sigmoid; without one (options.probability = false) a hard 0/1.
  double probability(const Eigen::VectorXd& x) const;

  int dimension() const { return dimension_; }
  bool trained() const { return dimension_ > 0; }
  const SvmTrainingSummary& summary() const { return summary_; }

  // The model as plain data (for saving; see svm_model_io in the sources).
  const Eigen::MatrixXd& support_vectors() const { return sv_; }      ///< rows
  const Eigen::VectorXd& coefficients() const { return coef_; }       ///< alpha_i y_i, positive class = +1
  const std::vector<int>& support_indices() const { return sv_index_; }  ///< rows of the training X
  double rho() const { return rho_; }
  double gamma() const { return gamma_; }
  double sigmoid_A() const { return prob_A_; }
  double sigmoid_B() const { return prob_B_; }
  bool has_probability() const { return has_probability_; }
  /// Rebuilds a model from its data (inverse of the accessors above); throws on inconsistent sizes.
  static BinarySvm from_parts(int dimension, Eigen::MatrixXd support_vectors, Eigen::VectorXd coefficients,
                              std::vector<int> support_indices, double rho, double gamma,
                              std::optional<std::pair<double, double>> sigmoid_AB, SvmTrainingSummary summary);

 private:
  int dimension_ = 0;
  Eigen::MatrixXd sv_;
  Eigen::VectorXd coef_;
  std::vector<int> sv_index_;
  double rho_ = 0;
  double gamma_ = 0;
  bool has_probability_ = false;
  double prob_A_ = 0, prob_B_ = 0;
  SvmTrainingSummary summary_;
};

/// Platt's sigmoid fitted to decision values and labels by [Lin07]'s Newton method with
/// regularised targets t_+ = (N_+ + 1)/(N_+ + 2), t_- = 1/(N_- + 2). Returns (A, B) with
/// P(positive | f) = 1 / (1 + exp(A f + B)). Exposed for its test.
std::pair<double, double> fit_platt_sigmoid(const std::vector<double>& decision_values, const std::vector<bool>& y);

/// Saves / loads one model as a JSON file (format "clothsense.svm", version 1), atomically.
void save_svm(const std::string& path, const BinarySvm& svm);
BinarySvm load_svm(const std::string& path);

}  // namespace clothsense::classification

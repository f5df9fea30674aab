#pragma once
// Private: BinarySvm <-> JSON, shared by svm.cpp (one model per file) and the lying models (many SVMs
// over one training matrix, stored once).

#include <nlohmann/json.hpp>

#include "clothsense/classification/svm.hpp"

namespace clothsense::classification::detail {

/// With `training_rows` the support vectors are written as row indices into it (they must be
/// its rows); without, the vectors themselves are written.
nlohmann::json svm_to_json(const BinarySvm& svm, bool support_vectors_as_indices);
/// Inverse; `training_rows` is required when the JSON holds indices. Throws clothsense::Error
/// naming `where` on malformed input.
BinarySvm svm_from_json(const nlohmann::json& j, const Eigen::MatrixXd* training_rows, const std::string& where);

nlohmann::json matrix_to_json(const Eigen::MatrixXd& m);
Eigen::MatrixXd matrix_from_json(const nlohmann::json& j, const std::string& where);
nlohmann::json vector_to_json(const Eigen::VectorXd& v);
Eigen::VectorXd vector_from_json(const nlohmann::json& j, const std::string& where);

/// Options <-> JSON (for the self-describing model files).
nlohmann::json svm_options_to_json(const SvmOptions& o);
SvmOptions svm_options_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace clothsense::classification::detail

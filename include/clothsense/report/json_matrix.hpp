#pragma once
/// \file json_matrix.hpp
/// A matrix (confusion counts, rates) as JSON rows, the form every report and CLI log uses.

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace clothsense::report {

/// `m` as an array of rows: [[m(0,0), m(0,1), ...], ...].
inline nlohmann::json matrix_json(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace clothsense::report

#include "clothsense/core/pose_json.hpp"

#include "clothsense/core/error.hpp"

namespace clothsense::core {

Eigen::Isometry3d pose_from_json(const nlohmann::json& value, const std::string& path, const std::string& field) {
  const std::string what = "field \"" + field + "\"";
  std::vector<double> m;
  auto number = [&](const nlohmann::json& v) {
    if (!v.is_number()) throw Error(path, what + " must be 16 numbers (row-major) or 4 rows of 4");
    m.push_back(v.get<double>());
  };
  if (value.is_array() && value.size() == 16) {
    for (const auto& v : value) number(v);
  } else if (value.is_array() && value.size() == 4) {
    for (const auto& row : value) {
      if (!row.is_array() || row.size() != 4) throw Error(path, what + " must be 16 numbers (row-major) or 4 rows of 4");
      for (const auto& v : row) number(v);
    }
  } else {
    throw Error(path, what + " must be 16 numbers (row-major) or 4 rows of 4");
  }
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = m[static_cast<std::size_t>(4 * r + c)];
  if (!T.allFinite()) throw Error(path, what + " must be finite");
  if (!(T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).isZero(1e-9)) throw Error(path, what + "'s last row must be 0 0 0 1");
  if (!(T.topLeftCorner<3, 3>().transpose() * T.topLeftCorner<3, 3>()).isIdentity(1e-6))
    throw Error(path, what + "'s rotation is not orthonormal");
  return Eigen::Isometry3d(T);
}

}  // namespace clothsense::core

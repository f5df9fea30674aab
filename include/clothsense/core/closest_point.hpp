#pragma once
/// \file closest_point.hpp
/// The point of a triangle nearest a point, as barycentric weights [Ericson, Real-Time Collision Detection,
/// §5.1.5], for float (the cloth's contacts) and double (the ground truth's surface distances).

#include <Eigen/Core>

namespace clothsense::core {

/// Barycentric weights (of a, b, c) of the point of triangle (a, b, c) nearest p; they sum to 1 and are >= 0.
template <typename Scalar>
Eigen::Matrix<Scalar, 3, 1> closest_barycentric(const Eigen::Matrix<Scalar, 3, 1>& p, const Eigen::Matrix<Scalar, 3, 1>& a,
                                                const Eigen::Matrix<Scalar, 3, 1>& b,
                                                const Eigen::Matrix<Scalar, 3, 1>& c) {
  using V = Eigen::Matrix<Scalar, 3, 1>;
  const V ab = b - a, ac = c - a, ap = p - a;
  const Scalar d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const V bp = p - b;
  const Scalar d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const Scalar vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const Scalar v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const V cp = p - c;
  const Scalar d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const Scalar vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const Scalar w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const Scalar va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const Scalar w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const Scalar denom = Scalar(1) / (va + vb + vc);
  const Scalar v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

}  // namespace clothsense::core

#pragma once
/// \file angle_bin.hpp
/// The bin of an angle atan2(y, x) among equal bins of [-pi, pi], found with a polynomial arctangent and exactly
/// the bin std::atan2's value falls into: the library's atan2 is called only where the polynomial's value lies
/// within its error bound of a bin edge (a band of 2 x 3e-5 rad at each inner edge: about 1e-4 of uniformly spread
/// angles). Inline: FPFH calls it once per pair.

#include <algorithm>
#include <cmath>

namespace clothsense::features {

/// Bound on |atan2_approx(y, x) - std::atan2(y, x)| [rad] for finite y, x: the polynomial's error, at most
/// 1.15e-5 on [0, 1] (at t = 0.396; [Abramowitz64] states 1e-5 for the rounded coefficients), plus the float
/// rounding of the division, the polynomial and the octant steps and std::atan2's own (under 1e-6 together),
/// with a margin; the tests measure the error.
constexpr float kAtan2ApproxBoundRad = 3e-5f;

/// atan2(y, x) in [-pi, pi] [rad] to within kAtan2ApproxBoundRad for finite y, x: the octant's
/// t = min(|x|, |y|) / max(|x|, |y|) in [0, 1], atan t = t (a1 + a3 t^2 + a5 t^4 + a7 t^6 + a9 t^8), then
/// pi/2 - . above the diagonal, pi - . left of the y axis, and y's sign. (+-0, +-0) as std::atan2.
inline float atan2_approx(float y, float x) {
  constexpr float kPiF = 3.14159265358979323846f, kHalfPiF = 1.57079632679489661923f;
  const float ax = std::fabs(x), ay = std::fabs(y);
  const float hi = std::max(ax, ay), lo = std::min(ax, ay);
  if (hi == 0.0f) return std::atan2(y, x);  // a signed zero or +-pi
  // [Abramowitz64 4.4.47] atan t = t (a1 + a3 t^2 + ... + a9 t^8) + e(t), |e(t)| <= 1.15e-5 for 0 <= t <= 1.
  const float t = lo / hi, s = t * t;
  float r = t * (0.9998660f + s * (-0.3302995f + s * (0.1801410f + s * (-0.0851330f + s * 0.0208351f))));
  if (ay > ax) r = kHalfPiF - r;  // atan(1/t) = pi/2 - atan t
  if (x < 0.0f) r = kPiF - r;
  return std::copysign(r, y);
}

/// The bin of angle a [rad] among `bins` equal bins of [-pi, pi]: clamp(floor(bins (a + pi) / (2 pi)), 0, bins - 1)
/// in float (pi falls into the last bin), as PCL bins FPFH's angle theta.
inline int angle_bin(float a, int bins) {
  constexpr float kPiF = 3.14159265358979323846f;
  // Truncation is floor here: they differ only below 0, where both clamp to bin 0.
  const int b = static_cast<int>(static_cast<float>(bins) * ((a + kPiF) / (2.0f * kPiF)));
  return std::clamp(b, 0, bins - 1);
}

/// angle_bin(std::atan2(y, x), bins) for finite y, x, from atan2_approx: angle_bin is monotone in its angle, so
/// when a - bound and a + bound fall into one bin, the library's value (within the bound of a) falls into it too;
/// otherwise the library's value is computed.
inline int atan2_bin(float y, float x, int bins) {
  const float a = atan2_approx(y, x);
  const int below = angle_bin(a - kAtan2ApproxBoundRad, bins), above = angle_bin(a + kAtan2ApproxBoundRad, bins);
  if (below == above) return below;
  return angle_bin(std::atan2(y, x), bins);  // near a bin edge
}

}  // namespace clothsense::features

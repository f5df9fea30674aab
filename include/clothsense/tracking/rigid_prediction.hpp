#pragma once
/// \file rigid_prediction.hpp
/// A rigid motion fitted robustly to the correspondences of Psi_C, to predict the mesh before minimising.
///
/// Departure from Diss §5.3 (an option, `TrackerOptions::predict_rigid`; off = [Diss]'s scheme, which starts each
/// frame from the previous mesh): the smoothness term K (second differences along collinear triplets,
/// [Diss Eq. 5.10]) vanishes on every affine map of the mesh, so nothing but the correspondences turns the mesh when
/// the garment turns in the image plane; with tens of sparse, partly wrong matches on nearly uniform cloth, the
/// semi-implicit scheme turns it only part of the way and the vertices slide. Here a rotation and translation are
/// fitted to the correspondences by RANSAC (three-point hypotheses, Umeyama's least squares on the inliers) and
/// applied to the mesh as the starting point; the energy is minimised from there as before.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/tracking/energy_terms.hpp"

namespace clothsense::tracking {

struct RigidPredictionOptions {
  double inlier_m = 0.01;        ///< a correspondence agrees with a motion within this distance [m]
  int iterations = 200;          ///< RANSAC hypotheses
  int min_inliers = 8;           ///< fewer inliers: no prediction
  double min_inlier_fraction = 0.3;  ///< ... or fewer than this fraction of the correspondences
  /// A held garment turns and moves little between frames at 30 Hz: a fitted motion beyond these bounds comes from
  /// matches on something else (the table, a falling sleeve after a release) and is not used.
  double max_rotation_deg = 15.0;
  double max_translation_m = 0.10;  ///< of the correspondences' centroid [m]
  std::optional<std::string> validate() const;  ///< nullopt = valid
};

struct RigidPrediction {
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();  ///< maps the previous mesh's points to the current
  int inliers = 0;
};

/// The rigid motion taking each correspondence's mesh point T_V(c-hat) = beta . (v_i, v_j, v_k) of `V` to its
/// target c [Diss Eqs. 5.12-5.13], fitted by RANSAC with a generator seeded by `seed` (same input, same result).
/// nullopt when too few correspondences agree or the motion is implausibly large (see the options). Throws clothsense::Error on invalid options.
std::optional<RigidPrediction> predict_rigid_motion(const Eigen::Matrix3Xd& V, const std::vector<Correspondence>& C,
                                                    const RigidPredictionOptions& options, std::uint64_t seed);

}  // namespace clothsense::tracking

#include <gtest/gtest.h>

#include <functional>

#include "clothsense/core/rng.hpp"
#include "clothsense/tracking/energy_terms.hpp"
#include "clothsense/tracking/tracking_mesh.hpp"

namespace clothsense::tracking {
namespace {

// A small mesh over a rectangle, randomly deformed.
struct GradientScene {
  TrackingMesh mesh;
  Eigen::SparseMatrix<double> K;
  Eigen::Matrix3Xd V;
  explicit GradientScene(std::uint64_t seed) {
    cv::Mat mask = cv::Mat::zeros(120, 160, CV_8U);
    mask(cv::Rect(30, 20, 80, 60)).setTo(255);
    const cv::Mat depth(120, 160, CV_32F, cv::Scalar(1.0f));
    mesh = *generate_mesh(mask, depth, core::Camera::kinect().scaled(0.25));
    K = smoothness_matrix(collinear_matrix(mesh));
    core::Rng rng(seed);
    V = mesh.vertices;
    for (int i = 0; i < V.cols(); ++i)
      for (int r = 0; r < 3; ++r) V(r, i) += rng.normal(0, 0.01);
  }
};

// Central differences of f at V against the analytic gradient g.
void check_gradient(const std::function<double(const Eigen::Matrix3Xd&, Eigen::Matrix3Xd*)>& f,
                    const Eigen::Matrix3Xd& V0) {
  Eigen::Matrix3Xd g;
  f(V0, &g);
  ASSERT_EQ(g.cols(), V0.cols());
  constexpr double kStep = 1e-6;  // [m]
  constexpr double kTol = 1e-6;   // the energies are quadratic: central differences are exact up to rounding
  double worst = 0;
  for (int i = 0; i < V0.cols(); ++i)
    for (int r = 0; r < 3; ++r) {
      Eigen::Matrix3Xd Vp = V0, Vm = V0;
      Vp(r, i) += kStep;
      Vm(r, i) -= kStep;
      const double fd = (f(Vp, nullptr) - f(Vm, nullptr)) / (2 * kStep);
      worst = std::max(worst, std::abs(fd - g(r, i)) / std::max(1.0, std::abs(g(r, i))));
    }
  EXPECT_LT(worst, kTol);
  EXPECT_GT(g.cwiseAbs().maxCoeff(), 1e-4) << "gradient vanishes: the check would prove nothing";
}

TEST(EnergyGradient, SmoothnessMatchesFiniteDifferencesSeed21) {
  GradientScene s(21);
  check_gradient([&](const Eigen::Matrix3Xd& V, Eigen::Matrix3Xd* g) { return smoothness_energy(V, s.K, g); }, s.V);
}

TEST(EnergyGradient, CorrespondenceMatchesFiniteDifferencesSeed22) {
  GradientScene s(22);
  core::Rng rng(22);
  std::vector<Correspondence> C;
  for (int k = 0; k < 40; ++k) {
    Correspondence c;
    c.triangle = s.mesh.faces[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(s.mesh.faces.size()) - 1))];
    const double b0 = rng.uniform(), b1 = rng.uniform() * (1 - b0);
    c.beta = Eigen::Vector3d(b0, b1, 1 - b0 - b1);
    c.target_m = Eigen::Vector3d(rng.normal(0, 0.1), rng.normal(0, 0.1), rng.uniform(0.8, 1.2));
    C.push_back(c);
  }
  check_gradient([&](const Eigen::Matrix3Xd& V, Eigen::Matrix3Xd* g) { return correspondence_energy(V, C, g); }, s.V);
}

TEST(EnergyGradient, DepthMatchesFiniteDifferencesSeed23) {
  GradientScene s(23);
  core::Rng rng(23);
  std::vector<DepthSample> D;
  for (int i = 0; i < s.V.cols(); i += 2) D.push_back({i, rng.uniform(0.9, 1.1)});
  check_gradient([&](const Eigen::Matrix3Xd& V, Eigen::Matrix3Xd* g) { return depth_energy(V, D, g); }, s.V);
}

TEST(EnergyGradient, BoundaryMatchesFiniteDifferencesSeed24) {
  GradientScene s(24);
  core::Rng rng(24);
  std::vector<BoundaryPair> P;
  for (int i : s.mesh.boundary_vertices()) {
    P.push_back(BoundaryPair{i, s.V.col(i) + Eigen::Vector3d(rng.normal(0, 0.01), rng.normal(0, 0.01), rng.normal(0, 0.01))});
    if (rng.bernoulli(0.5)) P.push_back(BoundaryPair{i, s.V.col(i) + Eigen::Vector3d(rng.normal(0, 0.01), 0, 0)});
  }
  check_gradient([&](const Eigen::Matrix3Xd& V, Eigen::Matrix3Xd* g) { return boundary_energy(V, P, g); }, s.V);
}

}  // namespace
}  // namespace clothsense::tracking

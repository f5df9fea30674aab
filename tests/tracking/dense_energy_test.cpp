#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <functional>
#include <opencv2/core/utility.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/tracking/dense_energy.hpp"
#include "clothsense/tracking/mesh_tracker.hpp"
#include "clothsense/tracking/tracking_mesh.hpp"
#include "textured_plane_scene.hpp"

namespace clothsense::tracking {
namespace {

// A small mesh over a rectangle (the rest shape) and a random deformation of it.
struct DenseScene {
  TrackingMesh mesh;
  ArapModel model;
  Eigen::Matrix3Xd V;
  explicit DenseScene(std::uint64_t seed, double sigma_m = 0.01) {
    cv::Mat mask = cv::Mat::zeros(120, 160, CV_8U);
    mask(cv::Rect(30, 20, 80, 60)).setTo(255);
    const cv::Mat depth(120, 160, CV_32F, cv::Scalar(1.0f));
    mesh = *generate_mesh(mask, depth, core::Camera::kinect().scaled(0.25));
    model = arap_model(mesh.vertices, mesh.faces);
    core::Rng rng(seed);
    V = mesh.vertices;
    for (int i = 0; i < V.cols(); ++i)
      for (int r = 0; r < 3; ++r) V(r, i) += rng.normal(0, sigma_m);
  }
};

// Central differences of f at V0 against the analytic gradient.
double worst_gradient_error(const std::function<double(const Eigen::Matrix3Xd&, Eigen::Matrix3Xd*)>& f,
                            const Eigen::Matrix3Xd& V0, double step_m) {
  Eigen::Matrix3Xd g;
  f(V0, &g);
  EXPECT_GT(g.cwiseAbs().maxCoeff(), 1e-4) << "gradient vanishes: the check would prove nothing";
  double worst = 0;
  for (int i = 0; i < V0.cols(); ++i)
    for (int r = 0; r < 3; ++r) {
      Eigen::Matrix3Xd Vp = V0, Vm = V0;
      Vp(r, i) += step_m;
      Vm(r, i) -= step_m;
      const double fd = (f(Vp, nullptr) - f(Vm, nullptr)) / (2 * step_m);
      worst = std::max(worst, std::abs(fd - g(r, i)) / std::max(1.0, std::abs(g(r, i))));
    }
  return worst;
}

TEST(Arap, EnergyAndGradientVanishForARotationAndTranslationOfTheRestShape) {
  DenseScene s(41);
  const Eigen::Isometry3d T = Eigen::Translation3d(0.1, -0.2, 0.3) *
                              Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized());
  const Eigen::Matrix3Xd V = T * s.model.rest;
  Eigen::Matrix3Xd g;
  constexpr double kTol = 1e-20;  // [m^2], rounding of a sum of exact zeros
  EXPECT_LT(arap_energy(V, s.model, &g), kTol);
  EXPECT_LT(g.cwiseAbs().maxCoeff(), 1e-9);
  // ... and the rotations found are the applied one.
  for (const auto& R : arap_rotations(V, s.model)) EXPECT_LT((R - T.linear()).norm(), 1e-9);
}

TEST(Arap, EnergyIsPositiveForAStretch) {
  DenseScene s(42);
  Eigen::Matrix3Xd V = s.model.rest;
  V.row(0) *= 1.1;  // 10 % longer along x
  EXPECT_GT(arap_energy(V, s.model), 1e-6);
}

TEST(Arap, GradientMatchesFiniteDifferencesSeed43) {
  // With the rotations recomputed at every evaluation (they are optimal, so the gradient needs no term for them).
  DenseScene s(43);
  constexpr double kStepM = 1e-6;
  constexpr double kTol = 1e-5;  // not quadratic: O(step^2) plus rounding
  EXPECT_LT(worst_gradient_error([&](const Eigen::Matrix3Xd& V, Eigen::Matrix3Xd* g) { return arap_energy(V, s.model, g); },
                                 s.V, kStepM),
            kTol);
}

TEST(Arap, GradientIsTwoLaplacianTimesVMinusTheRightHandSide) {
  DenseScene s(44);
  const auto R = arap_rotations(s.V, s.model);
  Eigen::Matrix3Xd g;
  arap_energy(s.V, s.model, &g, &R);
  const Eigen::SparseMatrix<double> L = arap_laplacian(s.model);
  const Eigen::Matrix3Xd want = 2 * (L * s.V.transpose()).transpose() - arap_rhs(s.model, R);
  EXPECT_LT((g - want).cwiseAbs().maxCoeff(), 1e-12);
  // The Laplacian of a constant is zero.
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(s.model.size());
  EXPECT_LT((L * ones).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(DenseEnergy, FlowAndPointToPlaneGradientsMatchFiniteDifferencesSeed45) {
  DenseScene s(45);
  core::Rng rng(45);
  std::vector<VertexTarget> T;
  std::vector<PlaneSample> P;
  for (int i = 0; i < s.V.cols(); i += 2) {
    VertexTarget t;
    t.vertex = i;
    t.target_m = s.V.col(i) + Eigen::Vector3d(rng.normal(0, 0.02), rng.normal(0, 0.02), rng.normal(0, 0.02));
    t.weight = rng.uniform(0.2, 1.0);
    T.push_back(t);
    PlaneSample p;
    p.vertex = i;
    p.point_m = t.target_m;
    p.normal = Eigen::Vector3d(rng.normal(0, 1), rng.normal(0, 1), rng.normal(0, 1)).normalized();
    P.push_back(p);
  }
  constexpr double kStepM = 1e-6;
  constexpr double kTol = 1e-6;  // quadratic energies: central differences exact up to rounding
  EXPECT_LT(worst_gradient_error([&](const Eigen::Matrix3Xd& V, Eigen::Matrix3Xd* g) { return dense_flow_energy(V, T, g); },
                                 s.V, kStepM),
            kTol);
  EXPECT_LT(worst_gradient_error(
                [&](const Eigen::Matrix3Xd& V, Eigen::Matrix3Xd* g) { return point_to_plane_energy(V, P, g); }, s.V,
                kStepM),
            kTol);
}

TEST(DenseEnergy, PointToPlaneSamplesOfATiltedPlaneHaveItsNormal) {
  test::PlaneScene scene;
  test::PlanePose pose;
  pose.R = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const core::RgbdFrame f = scene.render(pose);
  const cv::Mat mask = f.depth_m < 1.5f;
  auto mesh = generate_mesh(mask, f.depth_m, f.camera);
  ASSERT_TRUE(mesh);
  const auto P = sample_depth_planes(mesh->vertices, f.depth_m, mask, f.camera);
  ASSERT_GT(P.size(), 100u);
  // Depth is not linear in the image on a tilted plane (1/z is): bilinear depth is off by up to ~0.5 mm here.
  constexpr double kOnPlaneTolM = 0.001;
  int with_normal = 0;
  for (const auto& p : P) {
    const double c = std::abs(p.normal.dot(pose.R.col(2)));
    if (c > 0.999) ++with_normal;
    EXPECT_LT(std::abs((p.point_m - pose.centre_m).dot(pose.R.col(2))), kOnPlaneTolM);
  }
  EXPECT_GT(with_normal, static_cast<int>(0.8 * P.size()));  // the rest: at the border, the viewing ray
}

// The dense variant on a textured plane translated rigidly by `step` per frame: the worst per-frame RMS error [m]
// against the true position of the point each vertex was placed on in the first frame.
double track_plane_dense(std::uint64_t seed, const Eigen::Vector3d& step, int frames,
                         const std::string& variant) {
  test::PlaneScene scene;
  scene.texture = test::PlaneScene::random_texture(seed);
  test::PlanePose pose;
  TrackerOptions o;
  o.dense.enabled = true;
  o.variant = EnergyVariant::parse(variant);
  o.dense.flow.finest_scale = 0;  // full-resolution flow: the coarser default lags ~0.1 mm a frame on this plane
  o.segmentation.first_frame_mu_d_m = 1.0;
  const core::RgbdFrame f0 = scene.render(pose);
  const cv::Mat mask = segment_garment(f0, nullptr, o.segmentation, 1.0);
  auto mesh = generate_mesh(mask, f0.depth_m, f0.camera);
  if (!mesh) throw Error("test", "no mesh");
  MeshTracker tracker(*mesh, o);
  const auto r0 = tracker.track(f0);
  EXPECT_FALSE(r0.lost);
  const Eigen::Matrix3Xd V_ref = r0.vertices;
  double worst = 0;
  for (int t = 1; t <= frames; ++t) {
    pose.centre_m += step;
    const auto r = tracker.track(scene.render(pose));
    EXPECT_FALSE(r.lost) << "frame " << t;
    EXPECT_GT(r.correspondences, static_cast<int>(0.8 * mesh->size())) << "frame " << t;
    worst = std::max(worst, std::sqrt((r.vertices - (V_ref.colwise() + t * step)).colwise().squaredNorm().mean()));
  }
  return worst;
}

TEST(DenseTracking, ARigidlyTranslatedTexturedPlaneKeepsVertexIdentityWithin1mmSeed46) {
  // S+D+C: the dense flow term carries the lateral motion, point-to-plane depth the rest.
  constexpr double kTolM = 0.001;  // the 1 mm
  const double worst = track_plane_dense(46, Eigen::Vector3d(0.003, -0.002, 0.0), 8, "S+D+C");
  EXPECT_LT(worst, kTolM) << "worst per-frame RMS " << worst * 1000 << " mm";
}

TEST(DenseTracking, AFastTranslationOf2cmPerFrameIsFollowedWithin1mmSeed47) {
  constexpr double kTolM = 0.001;
  const double worst = track_plane_dense(47, Eigen::Vector3d(0.02, 0.01, 0.0), 5, "S+D+C");  // ~12 px at 1 m
  EXPECT_LT(worst, kTolM) << "worst per-frame RMS " << worst * 1000 << " mm";
}

TEST(DenseTracking, WithTheBoundaryTermATranslatedTexturedPlaneIsTrackedWithin2mmSeed48) {
  // S+D+C+B: the boundary vertices overhang the silhouette (triangles with more than 10 % object are kept) and
  // are pulled toward contour pixels, quantised to 1 px = 1.9 mm at 1 m (as with [Diss]'s energy).
  constexpr double kTolM = 0.002;
  const double worst = track_plane_dense(48, Eigen::Vector3d(0.003, -0.002, 0.0), 8, "S+D+C+B");
  EXPECT_LT(worst, kTolM) << "worst per-frame RMS " << worst * 1000 << " mm";
}

TEST(DenseFlow, TargetsOfATranslatedPlaneAreWhereItsPointsWentAndDoNotDependOnTheThreadCountSeed49) {
  test::PlaneScene scene;
  scene.texture = test::PlaneScene::random_texture(49);
  test::PlanePose pose;
  const core::RgbdFrame f0 = scene.render(pose);
  const Eigen::Vector3d step(0.01, 0.005, 0.0);  // [m], ~5 px at 1 m
  pose.centre_m += step;
  const core::RgbdFrame f1 = scene.render(pose);
  const cv::Mat m0 = f0.depth_m < 1.5f, m1 = f1.depth_m < 1.5f;
  auto mesh = generate_mesh(m0, f0.depth_m, f0.camera);
  ASSERT_TRUE(mesh);
  DenseFlowOptions o;
  o.finest_scale = 0;
  const DenseFlow flow(o);
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const auto one = flow.targets(f0.color, f0.depth_m, m0, f1.color, f1.depth_m, m1, mesh->vertices, f0.camera);
  cv::setNumThreads(4);
  const auto four = flow.targets(f0.color, f0.depth_m, m0, f1.color, f1.depth_m, m1, mesh->vertices, f0.camera);
  cv::setNumThreads(threads);
  ASSERT_EQ(one.size(), four.size());
  for (std::size_t k = 0; k < one.size(); ++k) EXPECT_EQ(one[k].target_m, four[k].target_m);
  // Inside the sheet (away from its edges, where the flow mixes sheet and wall), each target is its vertex moved.
  constexpr double kTolM = 0.001;
  std::vector<double> err;
  for (const auto& t : one)
    if (std::abs(mesh->vertices(0, t.vertex)) < 0.15 && std::abs(mesh->vertices(1, t.vertex)) < 0.1)
      err.push_back((t.target_m - (mesh->vertices.col(t.vertex) + step)).norm());
  ASSERT_GT(err.size(), 50u);
  std::nth_element(err.begin(), err.begin() + static_cast<long>(err.size() / 2), err.end());
  EXPECT_LT(err[err.size() / 2], kTolM) << "median target error";
}

TEST(DenseOptions, ValidateRejectsBadValues) {
  DenseOptions o;
  EXPECT_FALSE(o.validate());
  o.lambda_r = -1;
  EXPECT_TRUE(o.validate());
  o = DenseOptions{};
  o.max_iterations = 0;
  EXPECT_TRUE(o.validate());
  o = DenseOptions{};
  o.flow.preset = 3;
  EXPECT_TRUE(o.validate());
  TrackerOptions t;
  t.dense.huber_m = 0;
  EXPECT_TRUE(t.validate());
}

}  // namespace
}  // namespace clothsense::tracking

// Renderer tests: analytic depth of a plane, re-projection of every hit, hands in the mask.

#include "clothsense/simulation/render_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <thread>

#include "clothsense/core/error.hpp"

namespace cs = clothsense;
namespace sim = clothsense::simulation;

namespace {

// A plane through `point` with unit normal `normal`, as a finely enough meshed square of `size`.
sim::RenderObject plane_object(const Eigen::Vector3d& point, const Eigen::Vector3d& normal, double size,
                               std::uint8_t id) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), normal.normalized()).toRotationMatrix();
  T.translation() = point;
  sim::RenderObject o;
  o.mesh = sim::make_plane_mesh(size, size, 4, 4, T);
  o.instance_id = id;
  return o;
}

/// A tilted plane (id 7) that fills the Kinect's view: ground truth by construction for the per-pixel tests.
struct TiltedPlaneView {
  Eigen::Vector3d p0{0.05, -0.02, 0.1};
  Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  cs::core::Camera cam = cs::core::Camera::kinect();
  Eigen::Isometry3d T = sim::look_at({0.3, -1.0, 1.4}, {0.0, 0.0, 0.0});
  sim::RenderScene scene() const {
    sim::RenderScene s;
    s.objects.push_back(plane_object(p0, n, 6.0, 7));
    return s;
  }
  /// Direction in the world of pixel (x, y)'s ray, with unit camera z.
  Eigen::Vector3d ray(int x, int y) const {
    return T.linear() * Eigen::Vector3d((x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy, 1.0);
  }
};

}  // namespace

TEST(RenderScene, TiltedPlaneMatchesAnalyticDepth) {
  // Ground truth by construction: ray o + t·d (d has unit camera z, so t = depth) meets the plane
  // n·(p - p0) = 0 at t = n·(p0 - o) / n·d.
  constexpr double kDepthTolM = 1e-6;  // float storage of depth (~6e-8 m at 1.5 m) + float vertices
  const TiltedPlaneView v;
  const sim::RenderOutput out = sim::Renderer().render(v.scene(), v.cam, v.T);
  ASSERT_EQ(out.depth_m.cols, 640);
  ASSERT_EQ(out.depth_m.rows, 480);
  const Eigen::Vector3d o = v.T.translation();
  double worst = 0;
  for (int y = 0; y < v.cam.height; ++y)
    for (int x = 0; x < v.cam.width; ++x) {
      ASSERT_EQ(out.mask.at<std::uint8_t>(y, x), 7) << "pixel " << x << "," << y << " missed the plane";
      const double t = v.n.dot(v.p0 - o) / v.n.dot(v.ray(x, y));
      worst = std::max(worst, std::abs(out.depth_m.at<float>(y, x) - t));
    }
  EXPECT_LT(worst, kDepthTolM);
}

TEST(RenderScene, ViewCosOfATiltedPlaneIsTheAnalyticAngle) {
  // Ground truth by construction: on the plane with unit normal n, the ray of pixel (x, y) with direction d meets
  // the surface at cos θ = |n·d| / |d|, the same at every pixel of the ray's direction.
  constexpr double kCosTol = 1e-5;  // float normals and float arithmetic
  const TiltedPlaneView v;
  const sim::RenderOutput out = sim::Renderer().render(v.scene(), v.cam, v.T, sim::kRenderViewCos | sim::kRenderMask);
  ASSERT_EQ(out.view_cos.type(), CV_32F);
  double worst = 0, lo = 1, hi = 0;
  for (int y = 0; y < v.cam.height; ++y)
    for (int x = 0; x < v.cam.width; ++x) {
      ASSERT_EQ(out.mask.at<std::uint8_t>(y, x), 7);
      const Eigen::Vector3d d = v.ray(x, y);
      const double c = std::abs(v.n.dot(d)) / d.norm();
      lo = std::min(lo, c), hi = std::max(hi, c);
      worst = std::max(worst, std::abs(out.view_cos.at<float>(y, x) - c));
    }
  EXPECT_LT(worst, kCosTol);
  EXPECT_GT(hi - lo, 0.1);  // the angle varies over the image: the oracle is not one constant
  // Nothing hit: 0.
  const sim::RenderOutput empty = sim::Renderer().render(sim::RenderScene{}, v.cam, v.T, sim::kRenderViewCos);
  EXPECT_EQ(cv::countNonZero(empty.view_cos), 0);
}

TEST(RenderScene, EveryMaskedPixelReprojectsToItself) {
  constexpr double kReprojTolPx = 1e-3;  // barycentrics stored as float
  sim::RenderScene scene;
  scene.objects.push_back(sim::make_table(1.5, 1.0, 3));
  scene.objects.push_back(plane_object({0.1, 0.0, 0.15}, Eigen::Vector3d(0.5, 0.2, 1.0), 0.4, 1));
  scene.objects.push_back(plane_object({-0.2, 0.1, 0.05}, Eigen::Vector3d(-0.1, 0.4, 1.0), 0.3, 2));
  for (const auto& c : sim::make_hand({-0.1, -0.2, 0.25}, {-1.0, -0.5, 0.6})) scene.capsules.push_back(c);
  const cs::core::Camera cam = cs::core::Camera::kinect();
  const Eigen::Isometry3d T = sim::look_at({0.4, -0.6, 1.1}, {0.0, 0.0, 0.0});
  sim::Renderer renderer;
  const sim::RenderOutput out = renderer.render(scene, cam, T);
  int checked = 0, skin = 0;
  double worst = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      if (out.mask.at<std::uint8_t>(y, x) == sim::kMaskNone) continue;
      const auto p = sim::surface_point_world(scene, out, x, y);
      ASSERT_TRUE(p.has_value());
      const Eigen::Vector3d pc = T.inverse() * *p;
      EXPECT_NEAR(pc.z(), out.depth_m.at<float>(y, x), 1e-5);
      const Eigen::Vector2d px = cam.project(pc);
      worst = std::max(worst, (px - Eigen::Vector2d(x, y)).norm());
      ++checked;
      if (out.mask.at<std::uint8_t>(y, x) == sim::kMaskSkin) ++skin;
    }
  EXPECT_GT(checked, cam.width * cam.height / 2);
  EXPECT_GT(skin, 100);
  EXPECT_LT(worst, kReprojTolPx);
}

TEST(RenderScene, HandsAppearAsSkinInMaskAndDepth) {
  sim::RenderScene scene;
  scene.objects.push_back(sim::make_table(2.0, 2.0, 1));
  const Eigen::Vector3d grasp(0.0, 0.0, 0.3);
  for (const auto& c : sim::make_hand(grasp, {1.0, 0.0, 0.0})) scene.capsules.push_back(c);
  const Eigen::Isometry3d T = sim::overhead_pose(0.0, 0.0, 1.2);
  sim::Renderer renderer;
  const sim::RenderOutput out = renderer.render(scene, cs::core::Camera::kinect(), T);
  // The hand's axis point above the grasp: its top surface is at z = 0.3 + 0 (axis at 0.3) + r.
  const auto hand = scene.capsules[0];
  const Eigen::Vector3d top = 0.5 * (hand.a + hand.b) + Eigen::Vector3d(0, 0, hand.radius_m);
  const Eigen::Vector2d px = cs::core::Camera::kinect().project(T.inverse() * top);
  const int x = static_cast<int>(std::lround(px.x())), y = static_cast<int>(std::lround(px.y()));
  EXPECT_EQ(out.mask.at<std::uint8_t>(y, x), sim::kMaskSkin);
  EXPECT_NEAR(out.depth_m.at<float>(y, x), 1.2 - top.z(), 2e-4);  // curvature over half a pixel
  EXPECT_EQ(out.triangle.at<int>(y, x), -1);
  // Far away from the arm the table is seen.
  EXPECT_EQ(out.mask.at<std::uint8_t>(10, 10), sim::kMaskTable);
  const cv::Vec3b c = out.color.at<cv::Vec3b>(y, x);
  EXPECT_GT(c[2], c[0]);  // skin: more red than blue
}

TEST(RenderScene, HeightImageOfALiftedPlane) {
  sim::RenderScene scene;
  scene.objects.push_back(sim::make_table(3.0, 3.0, 1));
  scene.objects.push_back(plane_object({0.0, 0.0, 0.08}, Eigen::Vector3d::UnitZ(), 0.3, 1));
  sim::Renderer renderer;
  const sim::RenderOutput out = renderer.render(scene, cs::core::Camera::kinect(), sim::overhead_pose(0, 0, 1.0));
  const cv::Mat h = sim::height_image(out);
  EXPECT_NEAR(h.at<float>(240, 320), 0.08, 1e-6);
  EXPECT_NEAR(h.at<float>(5, 5), 0.0, 1e-6);
}

TEST(RenderScene, LambertianShadingOfAPlaneFacingTheLight) {
  // Plane normal = light direction, ambient + diffuse = 1 → colour = albedo exactly.
  sim::RenderScene scene;
  sim::RenderObject o = plane_object({0, 0, 0}, Eigen::Vector3d::UnitZ(), 4.0, 1);
  o.texture = cv::Mat(8, 8, CV_8UC3, cv::Scalar(40, 120, 200));
  scene.objects.push_back(o);
  scene.light.to_light_world = Eigen::Vector3d::UnitZ();
  scene.light.ambient = 0.3;
  scene.light.diffuse = 0.7;
  sim::Renderer renderer;
  sim::RenderOutput out = renderer.render(scene, cs::core::Camera::kinect(), sim::overhead_pose(0, 0, 1.0));
  EXPECT_EQ(out.color.at<cv::Vec3b>(100, 100), cv::Vec3b(40, 120, 200));
  // Tilt the light by 60°: shade = 0.3 + 0.7 cos 60° = 0.65.
  scene.light.to_light_world = Eigen::Vector3d(std::sin(M_PI / 3), 0, std::cos(M_PI / 3));
  out = renderer.render(scene, cs::core::Camera::kinect(), sim::overhead_pose(0, 0, 1.0));
  EXPECT_EQ(out.color.at<cv::Vec3b>(100, 100), cv::Vec3b(26, 78, 130));
}

TEST(RenderScene, RejectsTextureWithoutUvs) {
  sim::RenderScene scene;
  sim::RenderObject o = plane_object({0, 0, 0}, Eigen::Vector3d::UnitZ(), 1.0, 1);
  o.mesh.uvs.clear();
  o.texture = cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3));
  scene.objects.push_back(o);
  sim::Renderer renderer;
  EXPECT_THROW(renderer.render(scene, cs::core::Camera::kinect(), sim::overhead_pose(0, 0, 1)), cs::Error);
}

namespace {

// A scene with everything the renderer draws: a textured table, tilted planes, vertex colours and hands.
sim::RenderScene busy_scene() {
  sim::RenderScene scene;
  scene.objects.push_back(sim::make_table(1.5, 1.0, 3));
  scene.objects.push_back(plane_object({0.1, 0.0, 0.15}, Eigen::Vector3d(0.5, 0.2, 1.0), 0.4, 1));
  sim::RenderObject coloured = plane_object({-0.2, 0.1, 0.05}, Eigen::Vector3d(-0.1, 0.4, 1.0), 0.3, 2);
  for (std::size_t v = 0; v < coloured.mesh.vertices.size(); ++v)
    coloured.mesh.colors.push_back({static_cast<unsigned char>(40 * (v % 6)), 120, static_cast<unsigned char>(7 * v)});
  scene.objects.push_back(coloured);
  for (const auto& c : sim::make_hand({-0.1, -0.2, 0.25}, {-1.0, -0.5, 0.6})) scene.capsules.push_back(c);
  return scene;
}

bool same_bytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  return true;
}

void expect_same_render(const sim::RenderOutput& a, const sim::RenderOutput& b) {
  EXPECT_TRUE(same_bytes(a.color, b.color));
  EXPECT_TRUE(same_bytes(a.depth_m, b.depth_m));
  EXPECT_TRUE(same_bytes(a.mask, b.mask));
  EXPECT_TRUE(same_bytes(a.object, b.object));
  EXPECT_TRUE(same_bytes(a.triangle, b.triangle));
  EXPECT_TRUE(same_bytes(a.barycentric, b.barycentric));
  EXPECT_TRUE(same_bytes(a.normal_camera, b.normal_camera));
  EXPECT_TRUE(same_bytes(a.view_cos, b.view_cos));
}

// Distance from the ray o + s·d̂ (s ≥ 0) to the segment [a, b]: the minimum over the segment of the
// point-to-ray distance, by golden-section search (the distance is convex along the segment).
double ray_segment_distance(const Eigen::Vector3d& o, const Eigen::Vector3d& d_unit, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b) {
  auto dist = [&](double s) {
    const Eigen::Vector3d p = a + s * (b - a);
    const double along = std::max(0.0, (p - o).dot(d_unit));
    return (o + along * d_unit - p).norm();
  };
  double lo = 0, hi = 1;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int i = 0; i < 50; ++i) {  // 0.618^50 ≈ 4e-11 of the segment
    const double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
    if (dist(m1) < dist(m2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  return dist(0.5 * (lo + hi));
}

}  // namespace

TEST(RenderScene, SameSceneSameBytesAtOneAndTwoThreads) {
  const sim::RenderScene scene = busy_scene();
  const cs::core::Camera cam = cs::core::Camera::kinect();
  const Eigen::Isometry3d T = sim::look_at({0.4, -0.6, 1.1}, {0.0, 0.0, 0.0});
  sim::RenderOptions one, two, three;
  one.threads = 1;
  two.threads = 2;
  three.threads = 3;
  const sim::RenderOutput a = sim::Renderer(one).render(scene, cam, T);
  const sim::RenderOutput b = sim::Renderer(two).render(scene, cam, T);
  const sim::RenderOutput c = sim::Renderer(three).render(scene, cam, T);
  const sim::RenderOutput again = sim::Renderer(one).render(scene, cam, T);
  expect_same_render(a, b);
  expect_same_render(a, c);
  expect_same_render(a, again);
  EXPECT_GT(cv::countNonZero(a.mask == sim::kMaskSkin), 100);
  EXPECT_GT(cv::countNonZero(a.mask == 2), 100);  // the vertex-coloured plane is in view
}

TEST(RenderScene, OddImageSizeRendersEveryPixel) {
  // 4 × 4 ray packets: an image whose sides are not multiples of 4 still gets every pixel, and the same
  // pixels as the matching crop of a larger image with the same principal point.
  const sim::RenderScene scene = busy_scene();
  cs::core::Camera big = cs::core::Camera::kinect();
  cs::core::Camera odd = big;
  odd.width = 637;
  odd.height = 479;
  const Eigen::Isometry3d T = sim::look_at({0.4, -0.6, 1.1}, {0.0, 0.0, 0.0});
  sim::Renderer renderer;
  const sim::RenderOutput a = renderer.render(scene, big, T);
  const sim::RenderOutput b = renderer.render(scene, odd, T);
  const cv::Rect crop(0, 0, odd.width, odd.height);
  EXPECT_TRUE(same_bytes(a.depth_m(crop).clone(), b.depth_m));
  EXPECT_TRUE(same_bytes(a.color(crop).clone(), b.color));
  EXPECT_TRUE(same_bytes(a.mask(crop).clone(), b.mask));
}

TEST(RenderScene, CapsuleMaskMatchesRaySegmentDistance) {
  // Oracle: a ray meets a capsule iff it passes within the radius of its axis segment. Capsules in the
  // middle of the view, across the image border, and one reaching behind the camera (the whole image is
  // then searched), over nothing but sky.
  sim::RenderScene scene;
  const Eigen::Isometry3d T = sim::overhead_pose(0.0, 0.0, 1.0);
  sim::Capsule mid, border, behind;
  mid.a = {-0.1, 0.05, 0.3};
  mid.b = {0.12, -0.04, 0.45};
  mid.radius_m = 0.03;
  border.a = {0.45, 0.2, 0.1};
  border.b = {0.8, 0.35, 0.2};
  border.radius_m = 0.05;
  behind.a = {-0.2, -0.15, 0.5};
  behind.b = {-0.3, -0.25, 1.4};  // the far end lies above the camera (z = 1)
  behind.radius_m = 0.02;
  scene.capsules = {mid, border, behind};
  const cs::core::Camera cam = cs::core::Camera::kinect();
  sim::Renderer renderer;
  const sim::RenderOutput out = renderer.render(scene, cam, T);
  constexpr double kBoundaryTolM = 1e-6;  // rays this close to the surface may go either way
  int hits = 0, mismatches = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Eigen::Vector3d d = (T.linear() * Eigen::Vector3d((x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy, 1.0)).normalized();
      bool inside = false, unsure = false;
      for (const auto& c : scene.capsules) {
        const double gap = ray_segment_distance(T.translation(), d, c.a, c.b) - c.radius_m;
        inside |= gap < 0;
        unsure |= std::abs(gap) < kBoundaryTolM;
      }
      const bool skin = out.mask.at<std::uint8_t>(y, x) == sim::kMaskSkin;
      hits += skin;
      if (!unsure && skin != inside) ++mismatches;
    }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(hits, 1000);
}

TEST(RenderScene, ARenderHeldByTheCallerIsNeverReusedForTheNext) {
  // The renderer recycles output images only once their caller has let go of them.
  const sim::RenderScene busy = busy_scene();
  sim::RenderScene plain;
  plain.objects.push_back(plane_object({0, 0, 0}, Eigen::Vector3d::UnitZ(), 4.0, 9));
  const cs::core::Camera cam = cs::core::Camera::kinect();
  const Eigen::Isometry3d T = sim::look_at({0.4, -0.6, 1.1}, {0.0, 0.0, 0.0});
  sim::Renderer renderer;
  sim::RenderOutput held = renderer.render(busy, cam, T);
  const cv::Mat depth_copy = held.depth_m.clone(), color_copy = held.color.clone();
  for (int k = 0; k < 3; ++k) {
    sim::RenderOutput other = renderer.render(plain, cam, T);
    EXPECT_EQ(other.mask.at<std::uint8_t>(240, 320), 9);
    EXPECT_NE(other.depth_m.data, held.depth_m.data);
  }
  EXPECT_TRUE(same_bytes(held.depth_m, depth_copy));
  EXPECT_TRUE(same_bytes(held.color, color_copy));
  // Released images are reused and fully rewritten.
  held = sim::RenderOutput();
  const sim::RenderOutput again = renderer.render(busy, cam, T);
  EXPECT_TRUE(same_bytes(again.depth_m, depth_copy));
  EXPECT_TRUE(same_bytes(again.color, color_copy));
}

TEST(RenderScene, AnOutputSubsetWritesThoseImagesByteForByteAndLeavesTheOthersEmpty) {
  const sim::RenderScene scene = busy_scene();
  const cs::core::Camera cam = cs::core::Camera::kinect();
  const Eigen::Isometry3d T = sim::look_at({0.4, -0.6, 1.1}, {0.0, 0.0, 0.0});
  sim::RenderOptions one;
  one.threads = 1;
  const sim::Renderer renderer(one);
  const sim::RenderOutput all = renderer.render(scene, cam, T);
  const sim::RenderOutputSet sets[] = {sim::kRenderColor,  sim::kRenderDepth,  sim::kRenderMask,
                                       sim::kRenderHits,   sim::kRenderNormal, sim::kRenderSensor,
                                       sim::kRenderViewCos, sim::kRenderDepth | sim::kRenderHits};
  for (const sim::RenderOutputSet s : sets) {
    SCOPED_TRACE("output set " + std::to_string(s));
    const sim::RenderOutput out = renderer.render(scene, cam, T, s);
    auto check = [&](const cv::Mat& got, const cv::Mat& full, sim::RenderOutputSet flag) {
      if (s & flag) {
        EXPECT_TRUE(same_bytes(got, full));
      } else {
        EXPECT_TRUE(got.empty());
      }
    };
    check(out.color, all.color, sim::kRenderColor);
    check(out.depth_m, all.depth_m, sim::kRenderDepth);
    check(out.mask, all.mask, sim::kRenderMask);
    check(out.object, all.object, sim::kRenderHits);
    check(out.triangle, all.triangle, sim::kRenderHits);
    check(out.barycentric, all.barycentric, sim::kRenderHits);
    check(out.normal_camera, all.normal_camera, sim::kRenderNormal);
    check(out.view_cos, all.view_cos, sim::kRenderViewCos);
  }
  // Without hit images there is no surface point to look up; with them it is the full render's.
  const sim::RenderOutput no_hits = renderer.render(scene, cam, T, sim::kRenderSensor);
  EXPECT_FALSE(sim::surface_point_world(scene, no_hits, 320, 240).has_value());
  EXPECT_THROW(renderer.render(scene, cam, T, 0), cs::Error);
  EXPECT_THROW(renderer.render(scene, cam, T, sim::kRenderAll + 1), cs::Error);
}

// A texture finer than the pixels is read at its half level (2 × 2 texel means): a one-texel checkerboard seen
// from far away renders as its mean grey, from close up as its black and white squares; a renderer that has
// cached the half level renders the same bytes as a fresh one.
TEST(RenderScene, ATextureFinerThanThePixelsIsReadAtItsHalfLevel) {
  auto checker_scene = [](double size_m) {
    sim::RenderScene scene;
    sim::RenderObject o;
    o.mesh = sim::make_plane_mesh(size_m, size_m, 1, 1);
    o.texture.create(512, 512, CV_8UC3);
    for (int y = 0; y < 512; ++y)
      for (int x = 0; x < 512; ++x) o.texture.at<cv::Vec3b>(y, x) = (x + y) % 2 ? cv::Vec3b(250, 250, 250) : cv::Vec3b(10, 10, 10);
    scene.objects.push_back(o);
    scene.light.ambient = 1.0;
    scene.light.diffuse = 0.0;
    return scene;
  };
  const cs::core::Camera cam = cs::core::Camera::kinect();
  sim::RenderOptions one;
  one.threads = 1;
  const sim::Renderer renderer(one);
  // 0.512 m / 512 texels = 1 mm texels; at 2 m a pixel spans 2000 / 525 ≈ 3.8 mm.
  const sim::RenderScene far_scene = checker_scene(0.512);
  const sim::RenderOutput far = renderer.render(far_scene, cam, sim::overhead_pose(0, 0, 2.0));
  const cv::Rect centre(300, 220, 40, 40);
  double lo = 0, hi = 0;
  cv::minMaxLoc(far.color(centre).reshape(1), &lo, &hi);
  EXPECT_GE(lo, 125);
  EXPECT_LE(hi, 135);
  // At 0.2 m a pixel spans 0.38 mm: the full texture, its squares at full contrast.
  const sim::RenderOutput near = renderer.render(far_scene, cam, sim::overhead_pose(0, 0, 0.2));
  cv::minMaxLoc(near.color(centre).reshape(1), &lo, &hi);
  EXPECT_LT(lo, 30);
  EXPECT_GT(hi, 230);
  const sim::RenderOutput again = renderer.render(far_scene, cam, sim::overhead_pose(0, 0, 2.0));
  const sim::RenderOutput fresh = sim::Renderer(one).render(far_scene, cam, sim::overhead_pose(0, 0, 2.0));
  EXPECT_TRUE(same_bytes(far.color, again.color));
  EXPECT_TRUE(same_bytes(far.color, fresh.color));
  // Same bytes at 2 and 3 ray-casting threads, and from two threads sharing one fresh renderer (its cache).
  sim::RenderOptions two, three;
  two.threads = 2;
  three.threads = 3;
  EXPECT_TRUE(same_bytes(far.color, sim::Renderer(two).render(far_scene, cam, sim::overhead_pose(0, 0, 2.0)).color));
  EXPECT_TRUE(same_bytes(far.color, sim::Renderer(three).render(far_scene, cam, sim::overhead_pose(0, 0, 2.0)).color));
  const sim::Renderer shared(one);
  sim::RenderOutput from_a, from_b;
  std::thread a([&] { from_a = shared.render(far_scene, cam, sim::overhead_pose(0, 0, 2.0)); });
  std::thread b([&] { from_b = shared.render(far_scene, cam, sim::overhead_pose(0, 0, 2.0)); });
  a.join();
  b.join();
  EXPECT_TRUE(same_bytes(far.color, from_a.color));
  EXPECT_TRUE(same_bytes(far.color, from_b.color));
}

// A renderer builds the BVH of a geometry once and renders unchanged geometry again from it, never a changed one: a
// plane with one corner raised by 10 cm (one vertex, same face count) renders as on a fresh renderer, between renders
// of the flat plane (which stay the first render's bytes).
TEST(RenderScene, ChangedGeometryIsNeverRenderedFromACachedBvh) {
  auto plane_scene = [](float corner_z) {
    sim::RenderScene scene;
    sim::RenderObject o;
    o.mesh = sim::make_plane_mesh(1.0, 1.0, 4, 4);
    o.mesh.vertices[0].z() = corner_z;
    o.mesh.normals.clear();
    scene.objects.push_back(o);
    return scene;
  };
  const cs::core::Camera cam = cs::core::Camera::kinect();
  const Eigen::Isometry3d T = sim::look_at(Eigen::Vector3d(0.3, -0.9, 1.2), Eigen::Vector3d::Zero());
  sim::RenderOptions one;
  one.threads = 1;
  const sim::Renderer renderer(one);
  const sim::RenderOutput flat = renderer.render(plane_scene(0.0f), cam, T);
  const sim::RenderOutput raised = renderer.render(plane_scene(0.1f), cam, T);
  const sim::RenderOutput flat_again = renderer.render(plane_scene(0.0f), cam, T);
  const sim::RenderOutput raised_fresh = sim::Renderer(one).render(plane_scene(0.1f), cam, T);
  EXPECT_FALSE(same_bytes(raised.depth_m, flat.depth_m));
  EXPECT_TRUE(same_bytes(raised.depth_m, raised_fresh.depth_m));
  EXPECT_TRUE(same_bytes(raised.triangle, raised_fresh.triangle));
  EXPECT_TRUE(same_bytes(flat_again.depth_m, flat.depth_m));
  EXPECT_TRUE(same_bytes(flat_again.triangle, flat.triangle));
}

// A renderer shares the half level of a texture with its copies (a scene's table top is a fresh copy each frame),
// never with a texture of the same size and other pixels: a far view of a noise texture, of its copy and of the
// same noise with one texel changed each render as a fresh renderer renders them.
TEST(RenderScene, Seed9HalfLevelsAreSharedByCopiesOfATextureOnly) {
  cv::Mat noise(512, 512, CV_8UC3);
  cv::RNG rng(9);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat changed = noise.clone();
  changed.at<cv::Vec3b>(256, 256) = noise.at<cv::Vec3b>(256, 256) + cv::Vec3b(40, 40, 40);  // saturates at 255
  ASSERT_NE(changed.at<cv::Vec3b>(256, 256), noise.at<cv::Vec3b>(256, 256));
  auto scene_of = [](const cv::Mat& tex) {
    sim::RenderScene scene;
    sim::RenderObject o;
    o.mesh = sim::make_plane_mesh(0.512, 0.512, 1, 1);
    o.texture = tex;
    scene.objects.push_back(o);
    return scene;
  };
  const cs::core::Camera cam = cs::core::Camera::kinect();
  const Eigen::Isometry3d far = sim::overhead_pose(0, 0, 2.0);  // ~3.8 texels a pixel: the half level is read
  sim::RenderOptions one;
  one.threads = 1;
  const sim::Renderer renderer(one);
  const sim::RenderOutput original = renderer.render(scene_of(noise), cam, far, sim::kRenderColor);
  const sim::RenderOutput copy = renderer.render(scene_of(noise.clone()), cam, far, sim::kRenderColor);
  const sim::RenderOutput other = renderer.render(scene_of(changed), cam, far, sim::kRenderColor);
  EXPECT_TRUE(same_bytes(copy.color, original.color));
  EXPECT_TRUE(same_bytes(other.color, sim::Renderer(one).render(scene_of(changed), cam, far, sim::kRenderColor).color));
  EXPECT_FALSE(same_bytes(other.color, original.color));
}

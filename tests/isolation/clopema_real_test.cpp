// Isolation on the shared real Kinect frames of the CloPeMa garment dataset (../shared/data/clopema-example): colour
// 1280x1024 beside unregistered 640x480 depth of one garment lying on a wooden floor, no pose. The grasp point must
// lie inside the garment's annotated outline (poly_c, colour pixels) and well away from its edge.

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "clothsense/core/depth_registration.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/isolation/pile_analysis.hpp"
#include "support/clopema.hpp"
#include "support/test_paths.hpp"

namespace clothsense::isolation {
namespace {

/// The frame as `clothsense isolate --color --depth --registration kinect-sxga` reads it (Kinect intrinsics).
core::RgbdFrame clopema_frame(const std::string& id) {
  const auto dir = test::shared_data_dir() / "clopema-example";
  core::RgbdFrame f;
  f.color = core::read_color_image((dir / ("cloC" + id + ".png")).string());
  const cv::Mat depth = core::read_depth_png((dir / ("cloD" + id + ".png")).string(), 1000.0);
  f.depth_m = core::depth_in_color(depth, f.color.size(), core::DepthRegistration::kinect_sxga());
  const double fx = 525.0 * f.color.cols / 640.0;
  f.camera = core::Camera{fx, fx, (f.color.cols - 1) / 2.0, (f.color.rows - 1) / 2.0, f.color.cols, f.color.rows};
  return f;
}

/// The grasp's signed distance to the poly_c outline [colour px]: > 0 inside (even-odd, cv::pointPolygonTest).
double grasp_depth_inside_outline(const std::string& id) {
  const auto poly =
      test::read_clopema_annotation((test::shared_data_dir() / "clopema-example" / ("cloA" + id + ".yaml")).string()).poly_c;
  EXPECT_GE(poly.size(), 3u) << id;
  const PileAnalysis a = analyze_rgbd_pile(clopema_frame(id), std::nullopt);
  EXPECT_EQ(a.support_source, SupportSource::kFitted) << id;
  if (!a.grasp) {
    ADD_FAILURE() << id << ": no top item: " << a.no_top_message;
    return -1e9;
  }
  return cv::pointPolygonTest(poly, cv::Point2f(static_cast<float>(a.grasp->pixel.x), static_cast<float>(a.grasp->pixel.y)), true);
}

// The bar: inside the outline and at least 20 colour px from it (the registration's own error is up to ~16 px
// in x, see DepthRegistration::kinect_sxga).
constexpr double kMinInsidePx = 20;

TEST(RealFrames, GraspIsWellInsideTheFlatPantsCloPeMa00023) {
  CLOTHSENSE_REQUIRE_SHARED_DATA();
  EXPECT_GE(grasp_depth_inside_outline("00023"), kMinInsidePx);
}

TEST(RealFrames, GraspIsWellInsideTheWrinkledPoloCloPeMa01158) {
  CLOTHSENSE_REQUIRE_SHARED_DATA();
  EXPECT_GE(grasp_depth_inside_outline("01158"), kMinInsidePx);
}

TEST(RealFrames, GraspIsWellInsideTheFoldedPantsCloPeMa02321) {
  CLOTHSENSE_REQUIRE_SHARED_DATA();
  EXPECT_GE(grasp_depth_inside_outline("02321"), kMinInsidePx);
}

}  // namespace
}  // namespace clothsense::isolation

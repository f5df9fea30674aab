// Unfolding on the shared real Kinect depth of the CloPeMa garment dataset (../shared/data/clopema-example): 640x480
// 16-bit millimetres of a garment on a wooden floor about 1.0-1.3 m away, no calibration (Kinect intrinsics), the
// colour image (1280x1024, where the annotation lives) not registered to it: core::DepthRegistration::kinect_sxga()
// maps the annotation into depth pixels, to within ~8 depth px in x and ~2 in y.

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "clothsense/core/camera.hpp"
#include "clothsense/core/depth_registration.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/unfolding/flap_planner.hpp"
#include "clothsense/unfolding/height_image.hpp"
#include "clothsense/unfolding/unfold_planner.hpp"
#include "support/clopema.hpp"
#include "support/test_paths.hpp"

namespace clothsense::test {
namespace {

constexpr double kRegistrationTolPx = 8;  // DepthRegistration::kinect_sxga()'s error in x [depth px]

std::filesystem::path clopema(const std::string& file) { return shared_data_dir() / "clopema-example" / file; }

unfolding::HeightImage depth_height_image(const std::string& id, const unfolding::HeightFromDepthOptions& o = {}) {
  const cv::Mat depth = core::read_depth_png(clopema("cloD" + id + ".png").string(), 1000.0);
  return unfolding::height_image_from_depth(depth, core::Camera::kinect(), unfolding::TablePlaneOptions{}, o);
}

/// The annotation mapped into depth pixels.
std::vector<cv::Point2f> depth_poly(const ClopemaAnnotation& a) {
  std::vector<cv::Point2f> out;
  for (const auto& p : a.poly_c) out.push_back(colour_to_depth_px(p, core::DepthRegistration::kinect_sxga()));
  return out;
}

/// The garment in depth pixels: poly_c filled, with the quadrilaterals the outline cuts into it where a part is folded
/// over (CloPeMa traces a fold as fold, hem, hem, fold: the folded part lies inside the garment).
cv::Mat garment_mask(const ClopemaAnnotation& a) {
  const auto poly = depth_poly(a);
  std::vector<cv::Point> ipoly;
  for (const auto& p : poly) ipoly.emplace_back(cvRound(p.x), cvRound(p.y));
  cv::Mat m = cv::Mat::zeros(480, 640, CV_8U);
  cv::fillPoly(m, std::vector<std::vector<cv::Point>>{ipoly}, cv::Scalar(255));
  for (std::size_t i = 0; i + 3 < a.names.size(); ++i)
    if (a.names[i].rfind("fold", 0) == 0 && a.names[i] == a.names[i + 3])
      cv::fillPoly(m, std::vector<std::vector<cv::Point>>{{ipoly[i], ipoly[i + 1], ipoly[i + 2], ipoly[i + 3]}}, cv::Scalar(255));
  return m;
}

// The folded pants: one region covering the pants, no more than the registration's error beyond them.
TEST(ClopemaDepth, FoldedPants02321MaskIsOneRegionCoveringThePants) {
  CLOTHSENSE_REQUIRE_SHARED_DATA();
  const auto a = read_clopema_annotation(clopema("cloA02321.yaml").string());
  ASSERT_EQ(a.poly_c.size(), a.names.size());
  const cv::Mat garment = garment_mask(a);
  const auto img = depth_height_image("02321");
  cv::Mat labels;
  EXPECT_EQ(cv::connectedComponents(img.cloth_mask, labels, 8), 2);  // one region and the background
  cv::Mat near;
  cv::dilate(garment, near, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * 8 + 1, 2 * 8 + 1}));
  const double garment_px = cv::countNonZero(garment), mask_px = cv::countNonZero(img.cloth_mask);
  const double covered = cv::countNonZero(img.cloth_mask & garment) / garment_px;
  const double near_fraction = cv::countNonZero(img.cloth_mask & near) / mask_px;
  RecordProperty("covered", std::to_string(covered));
  RecordProperty("near_fraction", std::to_string(near_fraction));
  // Sanity bounds: the mask covers nearly all of the pants (measured 0.98: a single layer of denim is 4-7 mm up;
  // what is lost is the rim the registration shifts), and most of it lies within the registration's error of them
  // (measured 0.83: the rest is floor, bumps of the wooden boards touching the pants at its lower right).
  EXPECT_GE(covered, 0.9);
  EXPECT_GE(near_fraction, 0.8);
  EXPECT_LE(mask_px, 1.4 * garment_px);
  std::printf("02321: mask %.0f px, garment %.0f px, covered %.3f, within 8 px of the garment %.3f\n", mask_px, garment_px,
              covered, near_fraction);
  // [Diss]'s 5 mm threshold leaves the single-layer legs in pieces.
  const auto diss = depth_height_image("02321", unfolding::HeightFromDepthOptions::diss());
  const double diss_covered = cv::countNonZero(diss.cloth_mask & garment) / garment_px;
  std::printf("02321 diss mask: covered %.3f\n", diss_covered);
  EXPECT_LT(diss_covered, covered);
}

// The plan grasps the folded cuff of the left leg near its free end (the hem, left-leg-inner to left-leg-outer),
// well away from its fold line (fold_1 to fold_1).
TEST(ClopemaDepth, FoldedPants02321PlanGraspsTheFoldNearItsFreeEnd) {
  CLOTHSENSE_REQUIRE_SHARED_DATA();
  const auto a = read_clopema_annotation(clopema("cloA02321.yaml").string());
  const auto poly = depth_poly(a);
  const auto img = depth_height_image("02321");
  const unfolding::UnfoldOptions options;
  unfolding::FlapAnalysis f;
  const auto plan = unfolding::plan_flap(img, 1, options, &f);
  ASSERT_TRUE(f.found) << plan.note;
  ASSERT_TRUE(plan.action);
  const cv::Point g = plan.action->grasp_px;
  EXPECT_TRUE(img.cloth_mask.at<std::uint8_t>(g)) << g;
  // Which fold it is: the quadrilateral fold, hem, hem, fold of poly_c that holds the grasp.
  bool on_a_fold = false;
  for (std::size_t i = 0; i + 3 < a.names.size(); ++i) {
    if (!(a.names[i].rfind("fold", 0) == 0 && a.names[i] == a.names[i + 3])) continue;
    const std::vector<cv::Point2f> quad{poly[i], poly[i + 1], poly[i + 2], poly[i + 3]};
    if (cv::pointPolygonTest(quad, cv::Point2f(g), true) < -kRegistrationTolPx) continue;
    on_a_fold = true;
    // Its distance from the fold line as a fraction of the hem's (the free end = 1).
    const cv::Point2f fa = poly[i], fb = poly[i + 3], hem = 0.5f * (poly[i + 1] + poly[i + 2]);
    const cv::Point2f d = (fb - fa) / static_cast<float>(cv::norm(fb - fa));
    auto from_fold = [&](const cv::Point2f& p) { return std::abs((p - fa).x * d.y - (p - fa).y * d.x); };
    const double t = from_fold(cv::Point2f(g)) / from_fold(hem);
    std::printf("02321: grasp (%d, %d) on the fold %s..%s at %.2f of the way from the fold line to the hem\n", g.x, g.y,
                a.names[i].c_str(), a.names[i + 3].c_str(), t);
    EXPECT_GE(t, 0.6) << a.names[i];
    // The pull puts it down beyond the fold line (the flap opened).
    const cv::Point2f target(static_cast<float>(plan.action->target_px.x), static_cast<float>(plan.action->target_px.y));
    const double side_g = (cv::Point2f(g) - fa).x * d.y - (cv::Point2f(g) - fa).y * d.x;
    const double side_t = (target - fa).x * d.y - (target - fa).y * d.x;
    EXPECT_LT(side_g * side_t, 0) << "target " << target;
  }
  EXPECT_TRUE(on_a_fold) << "grasp " << g;
}

// Every shared CloPeMa depth image: a fitted table, a garment of sensible size, every planner's grasp on it.
TEST(ClopemaDepth, EveryFrameTableRemovedAndEveryPlannersGraspOnTheGarment) {
  CLOTHSENSE_REQUIRE_SHARED_DATA();
  for (const char* id : {"00023", "01158", "02321"}) {
    const auto a = read_clopema_annotation(clopema(std::string("cloA") + id + ".yaml").string());
    const cv::Mat garment = garment_mask(a);
    cv::Mat near;
    cv::dilate(garment, near, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * 8 + 1, 2 * 8 + 1}));
    for (const bool diss : {false, true}) {
      const auto img = depth_height_image(id, diss ? unfolding::HeightFromDepthOptions::diss() : unfolding::HeightFromDepthOptions{});
      const int cloth = cv::countNonZero(img.cloth_mask);
      // A garment spread on the table fills a good part of the 640x480 view, far from all of it.
      EXPECT_GT(cloth, 0.02 * img.cloth_mask.total()) << id;
      EXPECT_LT(cloth, 0.8 * img.cloth_mask.total()) << id;
      const auto options = diss ? unfolding::UnfoldOptions::diss() : unfolding::UnfoldOptions{};
      for (std::uint64_t seed : {1u, 2u}) {
        const auto plan = unfolding::plan_next(img, seed, options);
        ASSERT_TRUE(plan.action) << id << ": " << plan.note;
        const auto& p = *plan.action;
        EXPECT_TRUE(img.cloth_mask.at<std::uint8_t>(p.grasp_px)) << id;                   // on the mask
        EXPECT_TRUE(near.at<std::uint8_t>(p.grasp_px)) << id << " diss " << diss << " " << p.grasp_px;  // on the pants
        EXPECT_GT(p.grasp_point_m.z(), 0.0) << id;
        EXPECT_TRUE(p.grasp_point_m.allFinite());
        EXPECT_TRUE(p.target_point_m.allFinite());
        EXPECT_GT(p.distance_m, 0.0);
        if (seed == 1)
          std::printf("%s %s: grasp (%d, %d), %s\n", id, diss ? "diss" : "default", p.grasp_px.x, p.grasp_px.y,
                      plan.note.c_str());
      }
      for (int k = 0; k < 8; ++k) {
        const auto p1 = unfolding::plan_phase1(img, k, options);
        ASSERT_TRUE(p1.action) << id << " d" << k;
        EXPECT_TRUE(img.cloth_mask.at<std::uint8_t>(p1.action->grasp_px)) << id << " d" << k;
      }
    }
  }
}

}  // namespace
}  // namespace clothsense::test

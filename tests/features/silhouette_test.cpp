#include "clothsense/features/silhouette.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::features {
namespace {

cv::Mat ellipse_mask(cv::Size size, cv::Point centre, cv::Size axes, double angle_deg) {
  cv::Mat m = cv::Mat::zeros(size, CV_8UC1);
  cv::ellipse(m, centre, axes, angle_deg, 0, 360, cv::Scalar(255), cv::FILLED);
  return m;
}

TEST(Silhouette, EccentricityOfCircleIsNearZero) {
  const cv::Mat m = ellipse_mask({640, 480}, {320, 240}, {100, 100}, 0);
  constexpr double kTol = 0.05;  // pixel discretisation of a 100 px disc
  EXPECT_NEAR(silhouette_eccentricity(m), 0.0, kTol);
}

TEST(Silhouette, EccentricityOfEllipseMatchesAxes) {
  // A filled ellipse with semi-axes A >= B has second moments A²/4, B²/4: e = sqrt(1 - B²/A²).
  constexpr double kTol = 0.01;  // discretisation of the rasterised ellipse
  for (double angle : {0.0, 30.0, 90.0}) {
    const cv::Mat m = ellipse_mask({640, 480}, {320, 240}, {200, 100}, angle);
    EXPECT_NEAR(silhouette_eccentricity(m), std::sqrt(1.0 - 0.25), kTol) << angle;
  }
  const cv::Mat long_one = ellipse_mask({640, 480}, {320, 240}, {220, 10}, 45);
  EXPECT_GT(silhouette_eccentricity(long_one), 0.99);
  EXPECT_LE(silhouette_eccentricity(long_one), 1.0);
}

TEST(Silhouette, AreaCountsPixels) {
  cv::Mat m = cv::Mat::zeros(100, 100, CV_8UC1);
  m(cv::Rect(10, 20, 30, 40)).setTo(255);
  EXPECT_EQ(silhouette_area(m), 1200.0);
  EXPECT_EQ(silhouette_eccentricity(cv::Mat::zeros(10, 10, CV_8UC1)), 0.0);
}

TEST(Silhouette, BackgroundSubtractionRecoversShapeWithNoiseSeed3) {
  core::Rng rng(3);
  const cv::Mat truth = ellipse_mask({320, 240}, {160, 120}, {60, 90}, 10);
  cv::Mat bg(truth.size(), CV_8UC3, cv::Scalar(200, 190, 180));
  cv::Mat img = bg.clone();
  img.setTo(cv::Scalar(40, 90, 150), truth);
  for (int y = 0; y < img.rows; ++y)  // ±10 grey levels of sensor noise on every pixel
    for (int x = 0; x < img.cols; ++x)
      for (int c = 0; c < 3; ++c)
        img.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<std::uint8_t>(img.at<cv::Vec3b>(y, x)[c] + rng.uniform(-10, 10));
  img.at<cv::Vec3b>(5, 5) = cv::Vec3b(0, 0, 0);  // an isolated outlier the component filter drops
  for (const cv::Mat& background : {bg, estimate_plain_background(img)}) {
    const cv::Mat s = subtract_background(img, background);
    cv::Mat wrong;
    cv::bitwise_xor(s, truth, wrong);
    constexpr double kMaxWrongFraction = 0.01;  // boundary pixels under morphology
    EXPECT_LT(cv::countNonZero(wrong), kMaxWrongFraction * cv::countNonZero(truth));
    EXPECT_EQ(s.at<std::uint8_t>(5, 5), 0);
  }
}

TEST(Silhouette, FeaturesOfARectangle) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(200, 200, 200));
  const cv::Rect r(100, 50, 60, 120);
  img(r).setTo(cv::Scalar(20, 20, 20));
  cv::Mat sil = cv::Mat::zeros(img.size(), CV_8UC1);
  sil(r).setTo(255);
  const SilhouetteFeatures f = silhouette_features(img, sil);
  EXPECT_EQ(f.area_px, r.area());
  // Pixel columns of a w-wide rectangle have variance (w² - 1)/12 (discrete uniform).
  const double e = std::sqrt(1.0 - (60.0 * 60.0 - 1.0) / (120.0 * 120.0 - 1.0));
  EXPECT_NEAR(f.eccentricity, e, 1e-9);
  ASSERT_FALSE(f.silhouette_edges.empty());
  ASSERT_FALSE(f.gray_edges.empty());
  // Every edge pixel lies on (within a pixel of) the rectangle's outline.
  for (const auto* edges : {&f.silhouette_edges, &f.gray_edges})
    for (const cv::Point& p : *edges) {
      const int dx = std::min(std::abs(p.x - r.x), std::abs(p.x - (r.x + r.width - 1)));
      const int dy = std::min(std::abs(p.y - r.y), std::abs(p.y - (r.y + r.height - 1)));
      EXPECT_LE(std::min(dx, dy), 1) << p;
    }
  const SilhouetteFeatures none = silhouette_features(img, cv::Mat::zeros(img.size(), CV_8UC1));
  EXPECT_TRUE(none.empty());
  EXPECT_TRUE(none.silhouette_edges.empty());
}

TEST(Silhouette, BadInputThrows) {
  const cv::Mat img(10, 10, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THROW(subtract_background(img, cv::Mat(5, 5, CV_8UC3)), Error);
  EXPECT_THROW(subtract_background(cv::Mat(), img), Error);
  EXPECT_THROW(silhouette_features(img, cv::Mat::zeros(5, 5, CV_8UC1)), Error);
  SilhouetteOptions bad;
  bad.difference_threshold = -1;
  EXPECT_TRUE(bad.validate().has_value());
  EXPECT_THROW(subtract_background(img, img, bad), Error);
}

}  // namespace
}  // namespace clothsense::features

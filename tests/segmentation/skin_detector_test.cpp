#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/segmentation/skin_detector.hpp"
#include "support/test_paths.hpp"

namespace clothsense::segmentation {
namespace {

// Skin tones (BGR) around a few base colours with noise; "other" = blues, greens, greys.
cv::Vec3b jitter(core::Rng& rng, cv::Vec3b base, double sd) {
  cv::Vec3b c;
  for (int k = 0; k < 3; ++k) c[k] = cv::saturate_cast<uchar>(base[k] + rng.normal(0, sd));
  return c;
}
void make_training(core::Rng& rng, cv::Mat& img, cv::Mat& skin) {
  const cv::Vec3b skins[] = {{120, 150, 220}, {90, 120, 190}, {140, 170, 230}};
  const cv::Vec3b others[] = {{200, 60, 40}, {60, 160, 60}, {128, 128, 128}, {30, 30, 160}, {220, 220, 220}};
  img.create(100, 100, CV_8UC3);
  skin.create(100, 100, CV_8U);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x) {
      const bool s = x < 40;
      img.at<cv::Vec3b>(y, x) = s ? jitter(rng, skins[rng.uniform_int(0, 2)], 6) : jitter(rng, others[rng.uniform_int(0, 4)], 6);
      skin.at<uchar>(y, x) = s ? 255 : 0;
    }
}

TEST(SkinDetector, SeparatesSkinFromGarmentColoursSeed3Noise6) {
  core::Rng rng(3);
  SkinDetector d;
  for (int i = 0; i < 3; ++i) {
    cv::Mat img, skin;
    make_training(rng, img, skin);
    d.add_training_image(img, skin);
  }
  ASSERT_TRUE(d.trained());
  cv::Mat img, skin;
  make_training(rng, img, skin);  // held-out image, same distribution
  const cv::Mat det = d.detect(img);
  const double errors = cv::countNonZero(det != skin) / 10000.0;
  constexpr double kMaxErrorRate = 0.01;  // colours are separable in CrCb; only histogram-edge noise errs
  EXPECT_LT(errors, kMaxErrorRate);
}

TEST(SkinDetector, SaveLoadRoundTripGivesTheSameDecisionsSeed4) {
  core::Rng rng(4);
  SkinDetector d;
  cv::Mat img, skin;
  make_training(rng, img, skin);
  d.add_training_image(img, skin);
  const std::string path = (test::fresh_temp_dir("model") / "skin_model.txt").string();
  d.save(path);
  const SkinDetector e = SkinDetector::load(path);
  EXPECT_EQ(e.skin_samples(), d.skin_samples());
  EXPECT_EQ(e.other_samples(), d.other_samples());
  EXPECT_EQ(cv::countNonZero(e.detect(img) != d.detect(img)), 0);
}

TEST(SkinDetector, LoadRejectsAWrongVersion) {
  const std::string path = (test::fresh_temp_dir("model") / "skin_model_v99.txt").string();
  { std::ofstream(path) << "clothsense-skin-model 99\n"; }
  EXPECT_THROW(SkinDetector::load(path), Error);
}

TEST(SkinDetector, UntrainedDetectThrows) {
  SkinDetector d;
  EXPECT_THROW(d.detect(cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 0, 0))), Error);
}

TEST(SkinDetector, AColourNeverSeenInTrainingIsNotSkinSeed5) {
  // Trained on skin against greys only; a saturated blue garment (issue 9: the quick shirt, trained on a poster's
  // frames) falls in bins with no sample and must get the prior, 40 % skin here, below the 0.5 threshold.
  core::Rng rng(5);
  cv::Mat img(100, 100, CV_8UC3), skin(100, 100, CV_8U);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x) {
      const bool s = x < 40;
      img.at<cv::Vec3b>(y, x) = s ? jitter(rng, {120, 150, 220}, 6) : jitter(rng, {128, 128, 128}, 6);
      skin.at<uchar>(y, x) = s ? 255 : 0;
    }
  SkinDetector d;
  d.add_training_image(img, skin);
  const cv::Vec3b blue(200, 80, 20);
  constexpr double kPrior = 0.4, kTol = 1e-6;  // 4000 skin of 10000 pixels
  EXPECT_NEAR(d.skin_probability(blue), kPrior, kTol);
  EXPECT_EQ(cv::countNonZero(d.detect(cv::Mat(4, 4, CV_8UC3, cv::Scalar(blue[0], blue[1], blue[2])))), 0);
  EXPECT_GT(d.skin_probability({120, 150, 220}), 0.9);
}

}  // namespace
}  // namespace clothsense::segmentation

namespace clothsense::segmentation {
namespace {

TEST(SkinDetector, BuiltinFindsTheWorldsHandsAndTheGenericSkinBoxAndNotGarmentColours) {
  const SkinDetector d = SkinDetector::builtin();
  ASSERT_TRUE(d.trained());
  const cv::Vec3b hand(120, 150, 205);  // simulation::Capsule::color
  for (double k = 0.4; k <= 1.0; k += 0.05) {
    const cv::Vec3b c(cv::saturate_cast<uchar>(hand[0] * k), cv::saturate_cast<uchar>(hand[1] * k),
                      cv::saturate_cast<uchar>(hand[2] * k));
    EXPECT_GE(d.skin_probability(c), 0.5) << "hand at brightness " << k;
  }
  // Real skin tones inside the Chai-Ngan box (light to dark), and colours of clothing outside it.
  for (const cv::Vec3b c : {cv::Vec3b(150, 175, 225), cv::Vec3b(95, 125, 180), cv::Vec3b(60, 85, 130)})
    EXPECT_GE(d.skin_probability(c), 0.5) << c;
  for (const cv::Vec3b c : {cv::Vec3b(200, 60, 40), cv::Vec3b(60, 160, 60), cv::Vec3b(128, 128, 128),
                            cv::Vec3b(30, 30, 160), cv::Vec3b(220, 220, 220), cv::Vec3b(90, 40, 20)})
    EXPECT_LT(d.skin_probability(c), 0.5) << c;
  // Deterministic: two builds decide alike on every colour of a coarse cube.
  const SkinDetector e = SkinDetector::builtin();
  for (int b = 0; b < 256; b += 15)
    for (int g = 0; g < 256; g += 15)
      for (int r = 0; r < 256; r += 15) {
        const cv::Vec3b c(static_cast<uchar>(b), static_cast<uchar>(g), static_cast<uchar>(r));
        ASSERT_EQ(d.skin_probability(c), e.skin_probability(c));
      }
}

}  // namespace
}  // namespace clothsense::segmentation

#include "clothsense/isolation/frame_difference.hpp"

#include <gtest/gtest.h>

#include "clothsense/core/error.hpp"
#include "support/pile_stereo_scene.hpp"

namespace clothsense::isolation {
namespace {

test::PileStereoScene two_items(std::uint64_t seed) {
  test::PileStereoScene s = test::PileStereoScene::standard(seed);
  s.layers = {{-0.15, -0.15, 0.10, 0.10, 0.02, {40, 40, 180}}, {0.00, -0.05, 0.20, 0.15, 0.04, {170, 60, 30}}};
  return s;
}

TEST(FrameDifference, RemovedItemIsFlaggedSeed61) {
  test::PileStereoScene s = two_items(61);
  const cv::Mat before = s.render(1.0, 2.0).left;
  s.layers.pop_back();
  const cv::Mat after = s.render(1.0, 2.0).left;
  const FrameDifference d = difference_frames(before, after);
  EXPECT_TRUE(d.item_removed);
  EXPECT_GT(d.changed_fraction, 0.025);  // the top item covered ~3.2 % of the image (62x62 px of 400x300)
}

TEST(FrameDifference, SensorNoiseIsIgnoredNoiseSeed62Sigma4) {
  test::PileStereoScene s = two_items(62);
  const cv::Mat a = s.render(1.0, 4.0).left;
  cv::Mat b = a.clone();  // the same scene seen again: only fresh sensor noise differs
  core::Rng rng(64);
  for (int y = 0; y < b.rows; ++y)
    for (int x = 0; x < b.cols; ++x)
      for (int k = 0; k < 3; ++k) {
        uchar& v = b.at<cv::Vec3b>(y, x)[k];
        v = cv::saturate_cast<uchar>(v + rng.normal(0, 4));
      }
  const FrameDifference d = difference_frames(a, b);
  EXPECT_FALSE(d.item_removed);
  EXPECT_LT(d.changed_fraction, 0.001);
}

TEST(FrameDifference, LeavesBothImagesUntouchedSeed63) {
  test::PileStereoScene s = two_items(63);
  const cv::Mat before = s.render(1.0, 2.0).left;
  s.layers.pop_back();
  const cv::Mat after = s.render(1.0, 2.0).left;
  const cv::Mat before_copy = before.clone(), after_copy = after.clone();
  FrameDifferenceOptions o;
  o.blur_px = 5;
  difference_frames(before, after, o);
  // The extraction loop analyses the image it compared: blurring it in place would blur the next analysis's left image.
  EXPECT_EQ(cv::norm(before, before_copy, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(after, after_copy, cv::NORM_INF), 0.0);
}

TEST(FrameDifference, MismatchThrows) {
  EXPECT_THROW(difference_frames(cv::Mat(10, 10, CV_8UC3), cv::Mat(10, 11, CV_8UC3)), Error);
  EXPECT_THROW(difference_frames(cv::Mat(), cv::Mat()), Error);
  FrameDifferenceOptions o;
  o.blur_px = 4;
  EXPECT_THROW(difference_frames(cv::Mat(10, 10, CV_8U), cv::Mat(10, 10, CV_8U), o), Error);
}

}  // namespace
}  // namespace clothsense::isolation

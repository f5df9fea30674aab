#include "clothsense/core/frame_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/point_cloud.hpp"
#include "support/test_paths.hpp"

namespace fs = std::filesystem;

namespace clothsense::core {
namespace {

using test::fresh_temp_dir;
using test::shared_data_dir;

// Expects `fn` to throw clothsense::Error whose message contains `needle`.
template <typename Fn>
void expect_error_containing(Fn fn, const std::string& needle) {
  try {
    fn();
    ADD_FAILURE() << "no error; expected one containing \"" << needle << "\"";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

std::size_t file_count(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

cv::Mat ramp_depth(int w, int h) {
  cv::Mat d(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) d.at<float>(y, x) = 0.5f + 0.001f * static_cast<float>(x + 7 * y);
  d.at<float>(3, 4) = 0;  // no reading
  return d;
}

TEST(DepthPng, WriteThenReadIsEqualWithinQuantisation) {
  const fs::path dir = fresh_temp_dir("png");
  const cv::Mat d = ramp_depth(48, 36);
  for (double scale : {1000.0, 5000.0}) {
    const std::string p = (dir / ("d" + std::to_string(int(scale)) + ".png")).string();
    write_depth_png(p, d, scale);
    const cv::Mat back = read_depth_png(p, scale);
    EXPECT_LE(cv::norm(back, d, cv::NORM_INF), 0.5 / scale + 1e-7);
    EXPECT_EQ(back.at<float>(3, 4), 0.0f);
    // Exactly representable values come back exactly.
    write_depth_png(p, back, scale);
    EXPECT_EQ(cv::norm(read_depth_png(p, scale), back, cv::NORM_INF), 0.0);
  }
}

TEST(DepthPng, MissingFileTruncatedAndEightBitAreClearErrors) {
  const fs::path dir = fresh_temp_dir("bad");
  expect_error_containing([&] { read_depth_png((dir / "nope.png").string()); }, "no such file");

  const std::string good = (dir / "good.png").string();
  write_depth_png(good, ramp_depth(64, 48), 1000.0);
  const std::string text = read_text_file(good);
  const std::string trunc = (dir / "trunc.png").string();
  std::ofstream(trunc, std::ios::binary) << text.substr(0, 40);
  expect_error_containing([&] { read_depth_png(trunc); }, "truncated");

  const std::string eight = (dir / "eight.png").string();
  cv::imwrite(eight, cv::Mat(4, 4, CV_8U, cv::Scalar(9)));
  expect_error_containing([&] { read_depth_png(eight); }, "16-bit");
}

TEST(DepthPng, NanInFloatDepthIsRejectedAndNothingIsWritten) {
  const fs::path dir = fresh_temp_dir("nan");
  cv::Mat d = ramp_depth(8, 8);
  d.at<float>(1, 1) = std::numeric_limits<float>::quiet_NaN();
  expect_error_containing([&] { write_depth_png((dir / "x.png").string(), d); }, "NaN");
  EXPECT_EQ(file_count(dir), 0u);
}

TEST(CameraJson, RoundTrip) {
  const fs::path dir = fresh_temp_dir("cam");
  CameraInfo info{Camera{510.5, 511.25, 320.1, 241.7, 640, 480}, 5000.0};
  write_camera_json((dir / "camera.json").string(), info);
  const CameraInfo back = read_camera_json((dir / "camera.json").string());
  EXPECT_EQ(back.camera, info.camera);
  EXPECT_EQ(back.depth_scale, 5000.0);
}

TEST(CameraJson, MissingOrNegativeFieldIsNamed) {
  const fs::path dir = fresh_temp_dir("cambad");
  const std::string p = (dir / "camera.json").string();
  write_text_file(p, R"({"fx": 525, "fy": 525, "cx": 319.5, "width": 640, "height": 480})");
  expect_error_containing([&] { read_camera_json(p); }, "missing field \"cy\"");
  write_text_file(p, R"({"fx": -525, "fy": 525, "cx": 319.5, "cy": 239.5, "width": 640, "height": 480})");
  expect_error_containing([&] { read_camera_json(p); }, "fx must be in [1, 1e6] px, got -525");
  write_text_file(p, R"({"fx": 525, "fy": 525, "cx": 319.5, "cy": 239.5, "width": 640, "height": 480, "depth_scale": -1})");
  expect_error_containing([&] { read_camera_json(p); }, "depth_scale");
  write_text_file(p, "{not json");
  expect_error_containing([&] { read_camera_json(p); }, "not valid JSON");
  // A number beyond a double makes nlohmann's parser throw out_of_range, not parse_error (fuzz/camera_json_fuzz.cpp).
  write_text_file(p, R"({"fx": 1e999})");
  expect_error_containing([&] { read_camera_json(p); }, "not valid JSON");
}

// std::stoi threw std::out_of_range on a frame number beyond int (found by fuzz/frame_folder_fuzz.cpp).
TEST(FrameLayout, FrameNumberBeyondIntIsANamedError) {
  const fs::path dir = fresh_temp_dir("frame_number");
  write_text_file((dir / "99999999999.color.png").string(), "x");
  expect_error_containing([&] { FrameSequence seq(dir.string()); }, "frame number 99999999999 is out of range");
}

TEST(FrameLayout, OurLayoutWriteThenSequenceRead) {
  const fs::path dir = fresh_temp_dir("ours");
  RgbdFrame f;
  f.camera = Camera{60, 60, 23.5, 17.5, 48, 36};
  f.color = cv::Mat(36, 48, CV_8UC3, cv::Scalar(1, 2, 3));
  f.depth_m = ramp_depth(48, 36);
  write_frame(dir.string(), 0, f);
  write_frame(dir.string(), 1, f);
  const FrameSequence seq(dir.string());
  EXPECT_EQ(seq.layout(), FrameSequence::Layout::kClothsense);
  ASSERT_EQ(seq.size(), 2u);
  const RgbdFrame back = seq.read(1);
  EXPECT_EQ(back.camera, f.camera);
  EXPECT_EQ(cv::norm(back.color, f.color, cv::NORM_INF), 0.0);
  EXPECT_LE(cv::norm(back.depth_m, f.depth_m, cv::NORM_INF), 0.0005 + 1e-7);
  EXPECT_EQ(seq.frame_number(1), 1);
}

TEST(FrameLayout, ColourAndDepthOfDifferentSizesAreRejected) {
  const fs::path dir = fresh_temp_dir("sizes");
  cv::imwrite((dir / "c.png").string(), cv::Mat(36, 48, CV_8UC3, cv::Scalar(5, 5, 5)));
  write_depth_png((dir / "d.png").string(), ramp_depth(40, 32));
  expect_error_containing(
      [&] { read_frame_pair((dir / "c.png").string(), (dir / "d.png").string(), Camera{60, 60, 23.5, 17.5, 48, 36}); },
      "does not match color");
}

TEST(FrameLayout, FramesSmallerThanASensorGivesAreRejectedNamingTheFile) {
  // A 1x1 frame used to pass the readers and fail deep inside OpenCV (a maxFlow assertion in track, a setSize one in
  // convert).
  const fs::path dir = fresh_temp_dir("tiny");
  cv::imwrite((dir / "c.png").string(), cv::Mat(1, 1, CV_8UC3, cv::Scalar(5, 5, 5)));
  write_depth_png((dir / "d.png").string(), ramp_depth(31, 40));
  expect_error_containing([&] { read_color_image((dir / "c.png").string()); }, "c.png: image is 1x1 px, smaller than");
  expect_error_containing([&] { read_depth_png((dir / "d.png").string()); }, "d.png: image is 31x40 px");
  cv::imwrite((dir / "c32.png").string(), cv::Mat(32, 32, CV_8UC3, cv::Scalar(5, 5, 5)));
  EXPECT_EQ(read_color_image((dir / "c32.png").string()).size(), cv::Size(32, 32));
}

TEST(FrameLayout, TumAssociationFolder) {
  const fs::path dir = fresh_temp_dir("tum");
  fs::create_directories(dir / "rgb");
  fs::create_directories(dir / "depth");
  cv::imwrite((dir / "rgb" / "1.0.png").string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar(9, 9, 9)));
  cv::Mat raw(480, 640, CV_16U, cv::Scalar(10000));  // 2 m at 5000 units per metre
  cv::imwrite((dir / "depth" / "1.01.png").string(), raw);
  write_text_file((dir / "rgb.txt").string(), "# timestamp filename\n1.0 rgb/1.0.png\n");
  write_text_file((dir / "depth.txt").string(), "# timestamp filename\n1.01 depth/1.01.png\n");
  const FrameSequence seq(dir.string());
  EXPECT_EQ(seq.layout(), FrameSequence::Layout::kTum);
  ASSERT_EQ(seq.size(), 1u);
  const RgbdFrame f = seq.read(0);
  EXPECT_FLOAT_EQ(f.depth_m.at<float>(100, 100), 2.0f);
  EXPECT_DOUBLE_EQ(f.t_s, 1.0);
}

TEST(FrameLayout, EmptyFolderIsAnError) {
  const fs::path dir = fresh_temp_dir("empty");
  expect_error_containing([&] { FrameSequence seq(dir.string()); }, "no frames found");
}

// ---- real sensor data from ../shared/data

TEST(RealData, PrimeSenseFramesArePlausibleIndoorScenes) {
  CLOTHSENSE_REQUIRE_SHARED_DATA();
  const FrameSequence seq((shared_data_dir() / "open3d-rgbd").string());
  EXPECT_EQ(seq.layout(), FrameSequence::Layout::kMatchFile);
  ASSERT_EQ(seq.size(), 5u);
  EXPECT_DOUBLE_EQ(seq.camera_info().camera.fx, 525.0);
  EXPECT_DOUBLE_EQ(seq.camera_info().camera.cx, 319.5);
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const RgbdFrame f = seq.read(i);
    EXPECT_EQ(f.depth_m.cols, 640);
    const double valid = valid_depth_fraction(f.depth_m);
    EXPECT_GT(valid, 0.5) << "frame " << i;
    double lo, hi;
    cv::minMaxLoc(f.depth_m, &lo, &hi, nullptr, nullptr, f.depth_m > 0);
    EXPECT_GT(lo, 0.3);  // Kinect-class sensors see nothing nearer than ~0.4 m
    EXPECT_LT(hi, 10.0);  // a room
    const PointCloud cloud = back_project(f);
    for (std::size_t k = 0; k < cloud.size(); k += 97) {  // inside the frustum: projects into the image
      const Eigen::Vector2d px = f.camera.project(cloud.points[k].cast<double>());
      EXPECT_TRUE(f.camera.contains(px));
    }
  }
}

TEST(RealData, TumFrameWithScale5000HasTheMetricRangeOfARoom) {
  CLOTHSENSE_REQUIRE_SHARED_DATA();
  const fs::path tum = shared_data_dir() / "open3d-rgbd" / "tum";
  const RgbdFrame f = read_frame_pair((tum / "TUM_color.png").string(), (tum / "TUM_depth.png").string(),
                                      Camera::kinect(), 5000.0);
  cv::Scalar mean = cv::mean(f.depth_m, f.depth_m > 0);
  // The PrimeSense frames of the same kind of scene lie at 0.5-4 m; scale 1000 would put this one at ~1/5.
  EXPECT_GT(mean[0], 0.5);
  EXPECT_LT(mean[0], 5.0);
}

TEST(RealData, CloPeMaDepthIsMillimetresAroundOneMetre) {
  CLOTHSENSE_REQUIRE_SHARED_DATA();
  for (const char* name : {"cloD00023.png", "cloD01158.png", "cloD02321.png"}) {
    const cv::Mat d = read_depth_png((shared_data_dir() / "clopema-example" / name).string(), 1000.0);
    EXPECT_EQ(d.cols, 640);
    EXPECT_EQ(d.rows, 480);
    const double median_ish = cv::mean(d, d > 0)[0];
    EXPECT_GT(median_ish, 0.9) << name;
    EXPECT_LT(median_ish, 1.4) << name;
  }
}

}  // namespace
}  // namespace clothsense::core

#include "clothsense/stereo/stereo_calibration.hpp"

#include <gtest/gtest.h>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "support/test_paths.hpp"

namespace clothsense::stereo {
namespace {

TEST(StereoCalibration, WriteThenReadRoundTrips) {
  const auto dir = test::fresh_temp_dir("calib");
  StereoCalibration c;
  c.camera = core::Camera{520.5, 521.0, 320.2, 240.1, 640, 480};
  c.baseline_m = 0.12;
  c.min_disparity = 30;
  c.num_disparities = 48;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  T.translation() << 0.1, -0.2, 1.3;
  c.T_world_camera = T;
  const std::string path = (dir / "stereo.json").string();
  write_stereo_calibration(path, c);
  const StereoCalibration r = read_stereo_calibration(path);
  EXPECT_EQ(r.camera, c.camera);
  EXPECT_DOUBLE_EQ(r.baseline_m, 0.12);
  EXPECT_EQ(r.min_disparity, 30);
  EXPECT_EQ(r.num_disparities, 48);
  ASSERT_TRUE(r.T_world_camera.has_value());
  EXPECT_TRUE(r.T_world_camera->isApprox(T, 1e-12));
  EXPECT_NEAR(r.depth_from_disparity(r.disparity_from_depth(1.7)), 1.7, 1e-12);
}

TEST(StereoCalibration, MinimalFileAndErrorsNameTheField) {
  const auto dir = test::fresh_temp_dir("calib_min");
  const std::string path = (dir / "s.json").string();
  core::write_text_file(path, R"({"fx": 500, "fy": 500, "cx": 319.5, "cy": 239.5, "width": 640, "height": 480,
                                  "baseline_m": 0.1})");
  const StereoCalibration c = read_stereo_calibration(path);
  EXPECT_EQ(c.num_disparities, 64);
  EXPECT_FALSE(c.T_world_camera.has_value());

  core::write_text_file(path, R"({"fx": 500, "fy": 500, "cx": 319.5, "cy": 239.5, "width": 640, "height": 480})");
  try {
    read_stereo_calibration(path);
    FAIL() << "no baseline accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("baseline_m"), std::string::npos) << e.what();
  }
  core::write_text_file(path, R"({"fx": 500, "fy": 500, "cx": 319.5, "cy": 239.5, "width": 640, "height": 480,
                                  "baseline_m": 0.1, "T_world_camera": [1, 0, 0]})");
  EXPECT_THROW(read_stereo_calibration(path), Error);
  core::write_text_file(path, "not json");
  EXPECT_THROW(read_stereo_calibration(path), Error);
  EXPECT_THROW(read_stereo_calibration((dir / "missing.json").string()), Error);
}

// get<int>() of a float beyond int's range is undefined behaviour; every integer field is range-checked instead.
TEST(StereoCalibration, IntegerFieldOutsideTheIntRangeIsNamed) {
  const auto dir = test::fresh_temp_dir("calib_int");
  const std::string path = (dir / "s.json").string();
  for (const char* field : {R"("width": 1e300)", R"("num_disparities": -3e9)", R"("min_disparity": 0.5)"}) {
    core::write_text_file(path, std::string(R"({"fx": 500, "fy": 500, "cx": 319.5, "cy": 239.5, "width": 640,
                                              "height": 480, "baseline_m": 0.1, )") +
                                    field + "}");
    try {
      read_stereo_calibration(path);
      ADD_FAILURE() << field;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("must be an integer"), std::string::npos) << e.what();
    }
  }
}

// Issue 22, item 5: the pile datasets write "format_version"; a file of another version was read as current.
TEST(StereoCalibration, AnotherFormatVersionIsRefusedUnderEitherKey) {
  const auto dir = test::fresh_temp_dir("calib_version");
  const std::string path = (dir / "s.json").string();
  const std::string body = R"("fx": 500, "fy": 500, "cx": 319.5, "cy": 239.5, "width": 640, "height": 480, "baseline_m": 0.1)";
  core::write_text_file(path, "{\"format_version\": 1, " + body + "}");
  EXPECT_NO_THROW(read_stereo_calibration(path));
  for (const std::string key : {"format_version", "version"}) {
    core::write_text_file(path, "{\"" + key + "\": 9, " + body + "}");
    try {
      read_stereo_calibration(path);
      ADD_FAILURE() << key << " 9 accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(" 9"), std::string::npos) << e.what();
    }
  }
}

// Issue 22, item 8: the pile datasets write the left camera's pose as a nested 4 x 4 "T_world_left"; it was ignored.
TEST(StereoCalibration, PoseAsNestedTWorldLeftIsRead) {
  const auto dir = test::fresh_temp_dir("calib_left_pose");
  const std::string path = (dir / "s.json").string();
  core::write_text_file(path, R"({"format_version": 1, "fx": 500, "fy": 500, "cx": 319.5, "cy": 239.5, "width": 640,
    "height": 480, "baseline_m": 0.1, "T_world_left": [[1, 0, 0, 0.1], [0, -1, 0, 0.2], [0, 0, -1, 1.5], [0, 0, 0, 1]]})");
  const StereoCalibration c = read_stereo_calibration(path);
  ASSERT_TRUE(c.T_world_camera.has_value());
  EXPECT_TRUE(c.T_world_camera->translation().isApprox(Eigen::Vector3d(0.1, 0.2, 1.5)));
  EXPECT_DOUBLE_EQ(c.T_world_camera->linear()(1, 1), -1.0);
  core::write_text_file(path, R"({"fx": 500, "fy": 500, "cx": 319.5, "cy": 239.5, "width": 640, "height": 480,
    "baseline_m": 0.1, "T_world_left": [[1, 0, 0], [0, 1, 0]]})");
  try {
    read_stereo_calibration(path);
    ADD_FAILURE() << "a 2 x 3 pose accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("T_world_left"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace clothsense::stereo

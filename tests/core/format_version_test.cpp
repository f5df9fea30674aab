// Readers refuse files of another format version and values they cannot represent (issue 22, items 5 and 6).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/dataset_index.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/core/ply.hpp"
#include "support/test_paths.hpp"

namespace clothsense::test {
namespace {

/// The message of the clothsense::Error `f` throws; fails the test when it throws nothing.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no clothsense::Error thrown";
  return "";
}

const char* kCamera = R"({"format_version": %s, "fx": 525, "fy": 525, "cx": 319.5, "cy": 239.5, "width": %s,
  "height": 480})";

std::string camera_json(const std::string& version, const std::string& width) {
  char buf[512];
  std::snprintf(buf, sizeof buf, kCamera, version.c_str(), width.c_str());
  return buf;
}

TEST(FormatVersion, CameraJsonOfAnotherVersionIsRefusedNamingTheFile) {
  const auto dir = fresh_temp_dir("format_camera");
  const std::string path = (dir / "camera.json").string();
  core::write_text_file(path, camera_json("1", "640"));
  EXPECT_EQ(core::read_camera_json(path).camera.width, 640);
  for (const std::string v : {"99", "0", "\"1\"", "1.5"}) {
    core::write_text_file(path, camera_json(v, "640"));
    const std::string msg = error_of([&] { core::read_camera_json(path); });
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("format_version " + v), std::string::npos) << msg;
  }
}

TEST(FormatVersion, AbsurdCameraWidthSaysTheRangeNotAnOverflowedInt) {
  const auto dir = fresh_temp_dir("format_width");
  const std::string path = (dir / "camera.json").string();
  core::write_text_file(path, camera_json("1", "1e12"));
  const std::string msg = error_of([&] { core::read_camera_json(path); });
  EXPECT_NE(msg.find("1..65535"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("-2.14"), std::string::npos) << msg;
}

TEST(FormatVersion, DatasetIndexOfAnotherVersionIsRefused) {
  const auto dir = fresh_temp_dir("format_index");
  core::write_text_file((dir / "index.json").string(), R"({"format_version": 9, "kind": "pile", "items": []})");
  const std::string msg = error_of([&] { core::read_dataset_index(dir.string()); });
  EXPECT_NE(msg.find("format_version 9"), std::string::npos) << msg;
}

std::string ply_text(const std::string& comment, const std::string& x) {
  return "ply\nformat ascii 1.0\n" + comment + "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
         "element face 1\nproperty list uchar int vertex_indices\nend_header\n" + x + " 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
}

TEST(FormatVersion, PlyOfAnotherClothsenseVersionOrWithNaNVerticesIsRefused) {
  const auto dir = fresh_temp_dir("format_ply");
  const std::string path = (dir / "m.ply").string();
  core::write_text_file(path, ply_text("comment clothsense format_version 1\n", "0"));
  EXPECT_EQ(core::read_ply(path).vertices.size(), 3u);
  core::write_text_file(path, ply_text("comment made by another tool\n", "0"));  // foreign PLYs have no version
  EXPECT_EQ(core::read_ply(path).vertices.size(), 3u);
  core::write_text_file(path, ply_text("comment clothsense format_version 99\n", "0"));
  EXPECT_NE(error_of([&] { core::read_ply(path); }).find("format_version"), std::string::npos);
  // A binary PLY can carry NaN and inf (an ASCII one cannot be parsed with them at all).
  for (const float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                      "property float z\nend_header\n";
    const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, bad};
    bin.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
    core::write_text_file(path, bin);
    const std::string msg = error_of([&] { core::read_ply(path); });
    EXPECT_NE(msg.find("vertex 2 is not finite"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace clothsense::test

// Every skill command of the CLI on every shared real frame (../shared/data, see its README): the CloPeMa garments
// (colour 1280x1024 beside unregistered 640x480 depth, annotated), the Open3D PrimeSense sequence (5 frames of a
// room with a cloth-covered chair) and the TUM RGB-D frame (an office). Exit 0 and outputs within sanity bounds;
// the library-level checks of the same frames are in tests/isolation/clopema_real_test.cpp and
// tests/unfolding/clopema_depth_real_test.cpp.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "clothsense/core/frame_io.hpp"
#include "clothsense/core/ply.hpp"
#include "support/cli_runner.hpp"
#include "support/clopema.hpp"
#include "support/test_paths.hpp"

namespace clothsense::test {
namespace {

const char* const kClopemaIds[] = {"00023", "01158", "02321"};

std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }
std::filesystem::path clopema(const std::string& file) { return shared_data_dir() / "clopema-example" / file; }
std::filesystem::path open3d() { return shared_data_dir() / "open3d-rgbd"; }

nlohmann::json run_json(const std::string& args, const std::filesystem::path& dir) {
  const CliResult r = run_cli(args, dir);
  EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.err;
  if (r.exit_code != 0) return nullptr;
  return nlohmann::json::parse(r.out);
}

// isolate on the CloPeMa pairs: the grasp inside the garment's outline (poly_c, colour px).
TEST(RealDataCli, IsolateGraspsInsideEveryCloPeMaGarment) {
  CLOTHSENSE_REQUIRE_SHARED_DATA();
  const auto dir = fresh_temp_dir("isolate");
  for (const char* id : kClopemaIds) {
    const auto j = run_json("isolate --color " + q(clopema(std::string("cloC") + id + ".png")) + " --depth " +
                                q(clopema(std::string("cloD") + id + ".png")) + " --registration kinect-sxga",
                            dir);
    ASSERT_TRUE(j.is_object()) << id;
    ASSERT_TRUE(j.at("grasp").is_object()) << id << ": " << j.dump();
    const cv::Point2f g(j["grasp"]["pixel"][0].get<float>(), j["grasp"]["pixel"][1].get<float>());
    const auto poly = read_clopema_annotation(clopema(std::string("cloA") + id + ".yaml").string()).poly_c;
    EXPECT_GT(cv::pointPolygonTest(poly, g, true), 0.0) << id << " grasp " << g;
    EXPECT_GT(j["grasp"]["depth_m"].get<double>(), 0.9) << id;  // the floor is 1.0-1.3 m away
    EXPECT_LT(j["grasp"]["depth_m"].get<double>(), 1.4) << id;
  }
}

// isolate on the Open3D and TUM frames (no garment on a table: any top item, but a grasp in the image at a
// measured depth).
TEST(RealDataCli, IsolateOnEveryOpen3dAndTumFrameGivesAGraspInTheImage) {
  CLOTHSENSE_REQUIRE_SHARED_DATA();
  const auto dir = fresh_temp_dir("isolate");
  auto check = [](const nlohmann::json& j, const std::string& what) {
    ASSERT_TRUE(j.is_object()) << what;
    if (j.at("grasp").is_null()) {
      EXPECT_FALSE(j.at("no_top").is_null()) << what << ": no grasp and no reason";
      return;
    }
    const int x = j["grasp"]["pixel"][0], y = j["grasp"]["pixel"][1];
    EXPECT_TRUE(x >= 0 && x < 640 && y >= 0 && y < 480) << what;
    const double z = j["grasp"]["depth_m"];
    EXPECT_TRUE(std::isfinite(z) && z > 0.3 && z < 10) << what << " depth " << z;
  };
  for (int k = 0; k < 5; ++k)
    check(run_json("isolate --frame " + q(open3d()) + " --index " + std::to_string(k), dir), "open3d " + std::to_string(k));
  check(run_json("isolate --color " + q(open3d() / "tum" / "TUM_color.png") + " --depth " +
                     q(open3d() / "tum" / "TUM_depth.png") + " --depth-scale 5000",
                 dir),
        "tum");
}

// unfold plan on the CloPeMa depth (the table-top garments), default and [Diss]'s preset: the grasp on the cloth
// (a point above the fitted floor) and inside the garment (its annotated outline mapped into depth pixels, within the
// registration's 8 px).
TEST(RealDataCli, UnfoldPlanGraspsEveryCloPeMaGarment) {
  CLOTHSENSE_REQUIRE_SHARED_DATA();
  const auto dir = fresh_temp_dir("unfold");
  for (const char* id : kClopemaIds) {
    const auto a = read_clopema_annotation(clopema(std::string("cloA") + id + ".yaml").string());
    std::vector<cv::Point2f> poly;
    for (const auto& p : a.poly_c) poly.push_back(colour_to_depth_px(p, core::DepthRegistration::kinect_sxga()));
    for (const std::string preset : {"default", "diss"}) {
      const auto j = run_json("unfold plan --preset " + preset + " --depth " + q(clopema(std::string("cloD") + id + ".png")), dir);
      ASSERT_TRUE(j.is_object()) << id;
      ASSERT_TRUE(j.at("pull").is_object()) << id << " " << preset << ": " << j.dump();
      EXPECT_EQ(j["mask"]["method"], preset == "diss" ? "threshold" : "hysteresis");
      const cv::Point2f g(j["pull"]["grasp_px"][0].get<float>(), j["pull"]["grasp_px"][1].get<float>());
      // Inside the outline, or in a folded part the outline cuts out (CloPeMa's fold, hem, hem, fold).
      double inside = cv::pointPolygonTest(poly, g, true);
      for (std::size_t i = 0; i + 3 < a.names.size(); ++i)
        if (a.names[i].rfind("fold", 0) == 0 && a.names[i] == a.names[i + 3])
          inside = std::max(inside, cv::pointPolygonTest(std::vector<cv::Point2f>{poly[i], poly[i + 1], poly[i + 2], poly[i + 3]}, g, true));
      EXPECT_GT(inside, -8.0) << id << " " << preset << " grasp " << g;
      const double z = j["pull"]["grasp_point_m"][2];
      EXPECT_GT(z, 0.0) << id << " " << preset;   // on the cloth, above the floor
      EXPECT_LT(z, 0.05) << id << " " << preset;  // a garment lying flat
    }
  }
}

// unfold plan on the Open3D and TUM depth: not table-top views (a room, an office). A plan with its grasp in the
// image, or a one-line error naming why there is none (no table plane; a fitted "table" seen so obliquely that the
// cloth's rays miss it) -- never a crash or half a JSON.
TEST(RealDataCli, UnfoldPlanOnNonTableViewsPlansOrSaysWhyNot) {
  CLOTHSENSE_REQUIRE_SHARED_DATA();
  const auto dir = fresh_temp_dir("unfold");
  std::vector<std::string> runs;
  for (int k = 0; k < 5; ++k)
    runs.push_back("unfold plan --depth " + q(open3d() / "depth" / ("0000" + std::to_string(k) + ".png")) + " --camera " +
                   q(open3d() / "camera_primesense.json"));
  runs.push_back("unfold plan --depth " + q(open3d() / "tum" / "TUM_depth.png") + " --camera " +
                 q(open3d() / "camera_primesense.json"));
  for (const auto& args : runs) {
    const CliResult r = run_cli(args, dir);
    if (r.exit_code == 0) {
      const auto j = nlohmann::json::parse(r.out);
      if (j.at("pull").is_null()) continue;
      const int x = j["pull"]["grasp_px"][0], y = j["pull"]["grasp_px"][1];
      EXPECT_TRUE(x >= 0 && x < 640 && y >= 0 && y < 480) << args;
    } else {
      EXPECT_EQ(r.exit_code, 1) << args;
      EXPECT_TRUE(r.out.empty()) << args;
      EXPECT_EQ(line_count(r.err), 1) << args << "\n" << r.err;
    }
  }
}

// track on the Open3D sequence: five meshes whose vertices lie in front of the camera and project into the image.
TEST(RealDataCli, TrackOnTheOpen3dSequenceGivesAMeshInTheImageEveryFrame) {
  CLOTHSENSE_REQUIRE_SHARED_DATA();
  const auto dir = fresh_temp_dir("track");
  const CliResult r = run_cli("track " + q(open3d()) + " --out " + q(dir / "out"), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const core::Camera cam = core::read_camera_json((open3d() / "camera_primesense.json").string()).camera;
  const auto j = nlohmann::json::parse(core::read_text_file((dir / "out" / "track.json").string()));
  ASSERT_EQ(j.at("frames").size(), 5u);
  for (int k = 0; k < 5; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.mesh.ply", k);
    const core::Mesh m = core::read_ply((dir / "out" / name).string());
    ASSERT_GT(m.vertices.size(), 100u) << name;
    int inside = 0;
    for (const auto& v : m.vertices) {
      ASSERT_TRUE(v.allFinite()) << name;
      EXPECT_GT(v.z(), 0.3f) << name;  // in front of the camera, at least the sensor's range
      EXPECT_LT(v.z(), 10.0f) << name;
      const double x = cam.fx * v.x() / v.z() + cam.cx, y = cam.fy * v.y() / v.z() + cam.cy;
      inside += x >= -0.5 && x < cam.width - 0.5 && y >= -0.5 && y < cam.height - 0.5;
    }
    // The mesh covers what was seen: nearly every vertex projects into the image (the boundary may drift a little).
    EXPECT_GE(inside, 0.95 * static_cast<double>(m.vertices.size())) << name;
  }
}

// convert on every frame (the CloPeMa pairs with --registration): a coloured point cloud and a depth picture, most
// pixels with depth, depths in the sensor's range.
TEST(RealDataCli, ConvertEveryFrame) {
  CLOTHSENSE_REQUIRE_SHARED_DATA();
  const auto dir = fresh_temp_dir("convert");
  std::vector<std::pair<std::string, std::string>> runs;  // args, output stem
  for (int k = 0; k < 5; ++k)
    runs.push_back({q(open3d()) + " --index " + std::to_string(k), "00000" + std::to_string(k)});
  runs.push_back({"--color " + q(open3d() / "tum" / "TUM_color.png") + " --depth " + q(open3d() / "tum" / "TUM_depth.png") +
                      " --depth-scale 5000",
                  "TUM_depth"});
  for (const char* id : kClopemaIds)
    runs.push_back({"--color " + q(clopema(std::string("cloC") + id + ".png")) + " --depth " +
                        q(clopema(std::string("cloD") + id + ".png")) + " --registration kinect-sxga",
                    std::string("cloD") + id});
  for (const auto& [args, stem] : runs) {
    const auto out = dir / stem;
    const CliResult r = run_cli("convert " + args + " --out " + q(out), dir);
    ASSERT_EQ(r.exit_code, 0) << args << "\n" << r.err;
    EXPECT_TRUE(std::filesystem::exists(out / (stem + ".cloud.ply"))) << stem;
    EXPECT_TRUE(std::filesystem::exists(out / (stem + ".depth_vis.png"))) << stem;
    double valid = 0, lo = 0, hi = 0;
    ASSERT_EQ(std::sscanf(r.out.substr(r.out.find("valid depth")).c_str(), "valid depth %lf%%", &valid), 1) << r.out;
    ASSERT_EQ(std::sscanf(r.out.substr(r.out.find("range")).c_str(), "range %lf .. %lf m", &lo, &hi), 1 + 1) << r.out;
    EXPECT_NE(r.out.find(stem.rfind("clo", 0) == 0 ? "size 1280x1024" : "size 640x480"), std::string::npos) << r.out;
    const core::Mesh cloud = core::read_ply((out / (stem + ".cloud.ply")).string());
    EXPECT_EQ(cloud.colors.size(), cloud.vertices.size()) << stem;  // a coloured point per pixel with depth
    EXPECT_NE(r.out.find("points " + std::to_string(cloud.vertices.size())), std::string::npos) << r.out;
    EXPECT_GT(valid, 50.0) << stem;
    EXPECT_GT(lo, 0.3) << stem;
    EXPECT_LT(hi, 10.0) << stem;
    EXPECT_LE(lo, hi) << stem;
  }
}

}  // namespace
}  // namespace clothsense::test

// clothsense isolate: the top item of a pile and its grasp point [Diss §3.2], from an overhead stereo pair or an
// RGB-D frame, as JSON on stdout; optionally the [Diss Fig. 3.20] overlay picture.

#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/core/pose_json.hpp"
#include "clothsense/isolation/pile_analysis.hpp"
#include "clothsense/stereo/block_matching.hpp"
#include "clothsense/isolation/pile_analysis_json.hpp"
#include "clothsense/stereo/stereo_calibration.hpp"
#include "command.hpp"

namespace clothsense::app {

namespace {

using nlohmann::json;

struct IsolateArgs {
  std::string left, right, calib;
  std::string frame_dir, pose;
  int index = 0;
  std::string overlay;
  isolation::PileAnalysisOptions options;
  int min_disparity = -1, num_disparities = -1;  // -1 = the calibration's
  bool no_gain = false, no_check = false, euclidean = false;
  std::string engine = "sad";
};

/// T_world_camera from a JSON file with that field (16 numbers row-major or 4 rows of 4): a stereo calibration, a
/// simulated dataset's labels.json, or {"T_world_camera": [...]}.
Eigen::Isometry3d read_pose(const std::string& path) {
  json j;
  try {
    j = json::parse(core::read_text_file(path));
  } catch (const json::exception& e) {
    throw Error(path, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("T_world_camera")) throw Error(path, "missing field \"T_world_camera\"");
  return core::pose_from_json(j.at("T_world_camera"), path, "T_world_camera");
}


}  // namespace

Command register_isolate(CLI::App& app) {
  auto args = std::make_shared<IsolateArgs>();
  CLI::App* sub = app.add_subcommand(
      "isolate",
      "Find the top item of a laundry pile and its grasp point [Diss §3.2]: graph-based segmentation of the\n"
      "overhead image (foreground = segments not touching the border), relative height of each region from\n"
      "SAD stereo with gain matching and a left-right check (or from RGB-D depth), the region with the largest\n"
      "mean disparity as the top item, and the pixel farthest from its boundary as the grasp point.\n"
      "Input: --left/--right with --stereo-calib (docs/formats.md, \"Stereo calibration\"), or --frame DIR\n"
      "(an RGB-D frame folder) with an optional --pose. Prints JSON: every foreground region with its mean\n"
      "disparity / depth / height, the top one, and the grasp point (pixel, camera and world metres).");
  sub->add_option("--left", args->left, "left (reference) image of the rectified overhead pair");
  sub->add_option("--right", args->right, "right image of the pair");
  sub->add_option("--stereo-calib", args->calib, "stereo calibration JSON of the pair");
  sub->add_option("--frame", args->frame_dir, "RGB-D frame folder (NNNNNN.color.png/.depth.png + camera.json, or TUM)");
  sub->add_option("--index", args->index, "frame of --frame to use (0-based position)")->check(in_range(0, 999999));
  sub->add_option("--pose", args->pose,
                  "JSON with \"T_world_camera\" (16 numbers, row-major) for --frame: heights above the table and "
                  "world grasp point");
  sub->add_option("--overlay", args->overlay, "write the overlay PNG (segment boundaries, top region, red grasp point)");
  auto& o = args->options;
  sub->add_option("--k", o.segmentation.k_reference, "segmentation scale k at 320x240, scaled with the pixel count [Diss: 500]")
      ->check(in_range(0, 1000000.0, true));
  sub->add_option("--segmentation-width", o.segmentation.max_processing_width,
                  "shrink wider images to this width before segmenting; 0 = never [default 320, Diss's resolution]")
      ->check(in_range(0, 16384));
  sub->add_option("--min-region", o.min_region_fraction,
                  "smallest ranked region, fraction of the image [Diss: 0.0004 = 0.04 %]")
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--min-clearance", o.min_clearance_px,
                  "beyond Diss: leave out regions thinner than this (innermost pixel to boundary) [px, default 0 = off]")
      ->check(in_range(0, 1000));
  sub->add_option("--block-size", o.stereo.block_size, "SAD window side, odd [Diss: 11]")->check(in_range(1, 255));
  sub->add_option("--min-disparity", args->min_disparity, "smallest disparity searched [px] (default: calibration's)")
      ->check(CLI::Range(0, stereo::kMaxDisparityPx - 1));
  sub->add_option("--num-disparities", args->num_disparities, "disparities searched [px] (default: calibration's)")
      ->check(CLI::Range(1, stereo::kMaxDisparityPx));
  sub->add_option("--lr-max-diff", o.stereo.left_right_max_diff, "left-right check tolerance [px, default 1]")
      ->check(in_range(0, 8192));
  sub->add_option("--min-texture", o.stereo.min_texture,
                  "beyond Diss: drop disparities of windows whose mean |dI/dx| is below this [grey levels, default 0 = off]")
      ->check(in_range(0, 1000000.0));
  sub->add_option("--stereo-engine", args->engine,
                  "matcher: sad = the SAD written here, [Diss §3.2.2] exactly; bm = OpenCV's StereoBM (the same SAD on "
                  "x-Sobel-prefiltered images, 1/16 px); sgbm = OpenCV's semi-global matcher [default sad]")
      ->check(CLI::IsMember({"sad", "bm", "sgbm"}));
  sub->add_option("--uniqueness", o.stereo.uniqueness_ratio,
                  "beyond Diss, bm/sgbm: the best cost must beat every other disparity by this margin [%, default 0 = off]")
      ->check(in_range(0, 100));
  sub->add_option("--speckle-window", o.stereo.speckle_window_px,
                  "beyond Diss, bm/sgbm: remove disparity regions of fewer pixels than this [px, default 0 = off]")
      ->check(in_range(0, 1000000));
  sub->add_flag("--no-gain-matching", args->no_gain, "do not scale the right image's gain to the left's");
  sub->add_flag("--no-lr-check", args->no_check, "keep disparities the left-right check would remove");
  sub->add_flag("--euclidean", args->euclidean, "exact Euclidean distance for the grasp point instead of chamfer");

  auto run = [args]() -> int {
    const bool stereo_in = !args->left.empty() || !args->right.empty() || !args->calib.empty();
    const bool rgbd_in = !args->frame_dir.empty();
    if (stereo_in && rgbd_in) throw Error("isolate", "give either --left/--right/--stereo-calib or --frame, not both");
    if (!stereo_in && !rgbd_in) throw Error("isolate", "no input: give --left, --right and --stereo-calib, or --frame");
    if (stereo_in && (args->left.empty() || args->right.empty() || args->calib.empty()))
      throw Error("isolate", "--left, --right and --stereo-calib go together");
    if (!args->pose.empty() && stereo_in) throw Error("isolate", "--pose is for --frame; the stereo pose is in the calibration");

    isolation::PileAnalysisOptions options = args->options;
    options.stereo.match_gain = !args->no_gain;
    options.stereo.left_right_check = !args->no_check;
    options.stereo.engine = *stereo::parse_engine(args->engine);  // checked by the option
    options.grasp_distance = args->euclidean ? isolation::BoundaryDistance::kEuclidean : isolation::BoundaryDistance::kChamfer;
    if (auto bad = options.validate()) throw Error("isolate options", *bad);

    isolation::PileAnalysis a;
    cv::Mat image;
    if (stereo_in) {
      stereo::StereoCalibration calib = stereo::read_stereo_calibration(args->calib);
      if (args->min_disparity >= 0) calib.min_disparity = args->min_disparity;
      if (args->num_disparities > 0) calib.num_disparities = args->num_disparities;
      const cv::Mat left = core::read_color_image(args->left), right = core::read_color_image(args->right);
      a = isolation::analyze_stereo_pile(left, right, calib, options);
      image = left;
    } else {
      core::FrameSequence seq(args->frame_dir);
      const core::RgbdFrame frame = seq.read(static_cast<std::size_t>(args->index));
      std::optional<Eigen::Isometry3d> pose;
      if (!args->pose.empty()) pose = read_pose(args->pose);
      a = isolation::analyze_rgbd_pile(frame, pose, options);
      image = frame.color;
    }
    if (!args->overlay.empty()) core::write_image(args->overlay, isolation::draw_pile_analysis(image, a));
    std::printf("%s\n", isolation::pile_analysis_json(a).dump(2).c_str());
    return 0;
  };
  return {sub, run};
}

}  // namespace clothsense::app

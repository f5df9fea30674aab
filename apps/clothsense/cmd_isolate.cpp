// clothsense isolate: the top item of a pile and its grasp point [Diss §3.2], from an overhead stereo pair or an
// RGB-D frame, as JSON on stdout; optionally the [Diss Fig. 3.20] overlay picture.

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/depth_registration.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/core/pose_json.hpp"
#include "clothsense/isolation/pile_analysis.hpp"
#include "clothsense/isolation/pile_analysis_json.hpp"
#include "clothsense/stereo/block_matching.hpp"
#include "clothsense/stereo/stereo_calibration.hpp"
#include "command.hpp"

namespace clothsense::app {

namespace {

using nlohmann::json;

struct IsolateArgs {
  std::string left, right, calib;
  std::string frame_dir, pose;
  std::string color, depth, camera, registration;
  double depth_scale = 1000.0;
  int index = 0;
  std::string overlay;
  std::string preset = "default";
  OptionEdits<isolation::PileAnalysisOptions> edits;  // the options given on the command line, over the preset
  int min_disparity = -1, num_disparities = -1;       // -1 = the calibration's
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

/// A colour and a depth file, the depth resampled into the colour image when --registration is given.
core::RgbdFrame read_color_depth(const IsolateArgs& a) {
  return read_color_depth_files(a.color, a.depth, a.depth_scale, a.registration, a.camera, "isolate");
}

void add_analysis_options(CLI::App* sub, IsolateArgs& a) {
  using O = isolation::PileAnalysisOptions;
  add_preset_option(sub, a.preset,
                    "the best measured: clearance guard 3 px, StereoBM with uniqueness 15 % and speckles < 100 px "
                    "(diss: StereoBM unfiltered), RGB-D foreground above the support plane");
  a.edits
      .value<double>(
          sub, "--k", [](O& o, double v) { o.segmentation.k_reference = v; },
          "segmentation scale k at 320x240, scaled with the pixel count [500]")
      ->check(in_range(0, 1000000.0, true));
  a.edits
      .value<int>(
          sub, "--segmentation-width", [](O& o, int v) { o.segmentation.max_processing_width = v; },
          "shrink wider images to this width before segmenting; 0 = never [320, Diss's resolution]")
      ->check(in_range(0, 16384));
  a.edits
      .value<double>(
          sub, "--min-region", [](O& o, double v) { o.min_region_fraction = v; },
          "smallest ranked region, fraction of the image, border rule [Diss and default: 0.0004]")
      ->check(CLI::Range(0.0, 1.0));
  a.edits
      .value<double>(
          sub, "--min-clearance", [](O& o, double v) { o.min_clearance_px = v; },
          "leave out regions thinner than this (innermost pixel to boundary) [px; default 3, diss 0 = off]")
      ->check(in_range(0, 1000));
  a.edits
      .value<std::string>(
          sub, "--foreground", [](O& o, const std::string& v) { o.support.enabled = v == "plane"; },
          "RGB-D foreground: plane = segments above the support plane (default), border = segments "
          "not touching the image border (diss)")
      ->check(CLI::IsMember({"plane", "border"}));
  a.edits
      .value<double>(
          sub, "--min-height", [](O& o, double v) { o.support.min_height_m = v; },
          "plane foreground: a pixel this far above the support plane is on the pile [m, default 0.003]")
      ->check(CLI::Range(0.0, 0.999));
  a.edits
      .value<double>(
          sub, "--plane-min-region", [](O& o, double v) { o.support.min_region_fraction = v; },
          "plane foreground: smallest ranked region, fraction of the image [default 0.002]")
      ->check(CLI::Range(0.0, 0.999));
  a.edits
      .value<double>(
          sub, "--plane-min-clearance", [](O& o, double v) { o.support.min_clearance_m = v; },
          "plane foreground: ranked regions hold a disc of this radius around the grasp [m, default 0.015]")
      ->check(CLI::Range(0.0, 0.999));
}

void add_stereo_options(CLI::App* sub, IsolateArgs& a) {
  using O = isolation::PileAnalysisOptions;
  a.edits
      .value<int>(
          sub, "--block-size", [](O& o, int v) { o.stereo.block_size = v; }, "SAD window side, odd [Diss: 11]")
      ->check(in_range(1, 255));
  sub->add_option("--min-disparity", a.min_disparity, "smallest disparity searched [px] (default: calibration's)")
      ->check(CLI::Range(0, stereo::kMaxDisparityPx - 1));
  sub->add_option("--num-disparities", a.num_disparities, "disparities searched [px] (default: calibration's)")
      ->check(CLI::Range(1, stereo::kMaxDisparityPx));
  a.edits
      .value<int>(
          sub, "--lr-max-diff", [](O& o, int v) { o.stereo.left_right_max_diff = v; },
          "left-right check tolerance [px, default 1]")
      ->check(in_range(0, 8192));
  a.edits
      .value<double>(
          sub, "--min-texture", [](O& o, double v) { o.stereo.min_texture = v; },
          "drop disparities of windows whose mean |dI/dx| is below this [grey levels; 0 = off, the default and diss]")
      ->check(in_range(0, 1000000.0));
  a.edits
      .value<std::string>(
          sub, "--stereo-engine", [](O& o, const std::string& v) { o.stereo.engine = *stereo::parse_engine(v); },
          "matcher: bm = OpenCV's StereoBM, [Diss §3.2.2]'s SAD on x-Sobel-prefiltered images, 1/16 px (the default "
          "and diss); sgbm = OpenCV's semi-global matcher; sad = the SAD written here to the letter of [Diss "
          "§3.2.2], kept as the reference [bm]")
      ->check(CLI::IsMember({"sad", "bm", "sgbm"}));
  a.edits
      .value<int>(
          sub, "--uniqueness", [](O& o, int v) { o.stereo.uniqueness_ratio = v; },
          "beyond Diss, bm/sgbm: the best cost must beat every other disparity by this margin [%; default 15, diss 0 = off]")
      ->check(in_range(0, 100));
  a.edits
      .value<int>(
          sub, "--speckle-window", [](O& o, int v) { o.stereo.speckle_window_px = v; },
          "beyond Diss, bm/sgbm: remove disparity regions of fewer pixels than this [px; default 100, diss 0 = off]")
      ->check(in_range(0, 1000000));
  a.edits.flag(
      sub, "--no-gain-matching", [](O& o) { o.stereo.match_gain = false; },
      "do not scale the right image's gain to the left's");
  a.edits.flag(
      sub, "--no-lr-check", [](O& o) { o.stereo.left_right_check = false; },
      "keep disparities the left-right check would remove");
  a.edits.flag(
      sub, "--euclidean", [](O& o) { o.grasp_distance = isolation::BoundaryDistance::kEuclidean; },
      "exact Euclidean distance for the grasp point instead of chamfer");
}

/// The analysis of whichever input the flags name.
isolation::PileAnalysis analyse_input(const IsolateArgs& a, const isolation::PileAnalysisOptions& options,
                                      cv::Mat& image) {
  const bool stereo_in = !a.left.empty() || !a.right.empty() || !a.calib.empty();
  const bool frame_in = !a.frame_dir.empty();
  const bool pair_in = !a.color.empty() || !a.depth.empty();
  if (stereo_in + frame_in + pair_in > 1)
    throw Error("isolate", "give one input: --left/--right/--stereo-calib, --frame, or --color/--depth");
  if (!stereo_in && !frame_in && !pair_in)
    throw Error("isolate", "no input: give --left, --right and --stereo-calib, --frame, or --color and --depth");
  if (stereo_in && (a.left.empty() || a.right.empty() || a.calib.empty()))
    throw Error("isolate", "--left, --right and --stereo-calib go together");
  if (pair_in && (a.color.empty() || a.depth.empty())) throw Error("isolate", "--color and --depth go together");
  if (!a.pose.empty() && stereo_in)
    throw Error("isolate", "--pose is for RGB-D input; the stereo pose is in the calibration");
  if (!pair_in && (!a.registration.empty() || !a.camera.empty()))
    throw Error("isolate", "--registration and --camera are for --color/--depth");
  if (stereo_in) {
    stereo::StereoCalibration calib = stereo::read_stereo_calibration(a.calib);
    if (a.min_disparity >= 0) calib.min_disparity = a.min_disparity;
    if (a.num_disparities > 0) calib.num_disparities = a.num_disparities;
    const cv::Mat left = core::read_color_image(a.left), right = core::read_color_image(a.right);
    image = left;
    return isolation::analyze_stereo_pile(left, right, calib, options);
  }
  const core::RgbdFrame frame =
      frame_in ? core::FrameSequence(a.frame_dir).read(static_cast<std::size_t>(a.index)) : read_color_depth(a);
  std::optional<Eigen::Isometry3d> pose;
  if (!a.pose.empty()) pose = read_pose(a.pose);
  image = frame.color;
  return isolation::analyze_rgbd_pile(frame, pose, options);
}

}  // namespace

Command register_isolate(CLI::App& app) {
  auto args = std::make_shared<IsolateArgs>();
  CLI::App* sub = app.add_subcommand(
      "isolate",
      "Find the top item of a laundry pile and its grasp point [Diss §3.2]: graph-based segmentation of the\n"
      "overhead image, the foreground regions (--preset diss: segments not touching the border; default, with\n"
      "depth: segments above the support plane, which is fitted to the depth when no --pose is given), their\n"
      "relative height from SAD stereo (OpenCV's StereoBM) with gain matching and a left-right check (or from\n"
      "RGB-D depth), the "
      "highest region as the top item, and the pixel farthest from its boundary as the grasp point.\n"
      "Input: --left/--right with --stereo-calib (docs/formats.md, \"Stereo calibration\"), --frame DIR (an\n"
      "RGB-D frame folder), or --color/--depth files (with --registration when they are not registered).\n"
      "Prints JSON: every foreground region with its mean disparity / depth / height, the top one, the grasp\n"
      "point (pixel, camera and world metres), the support plane, and why there is no top item when there is none.");
  sub->add_option("--left", args->left, "left (reference) image of the rectified overhead pair");
  sub->add_option("--right", args->right, "right image of the pair");
  sub->add_option("--stereo-calib", args->calib, "stereo calibration JSON of the pair");
  sub->add_option("--frame", args->frame_dir, "RGB-D frame folder (NNNNNN.color.png/.depth.png + camera.json, or TUM)");
  sub->add_option("--index", args->index, "frame of --frame to use (0-based position)")->check(in_range(0, 999999));
  sub->add_option("--color", args->color, "colour image of an RGB-D pair (with --depth)");
  sub->add_option("--depth", args->depth, "16-bit depth PNG of the pair, in units of --depth-scale");
  sub->add_option("--depth-scale", args->depth_scale, "depth units per metre of --depth [1000 = mm]")
      ->check(in_range(0, 1000000.0, true));
  sub->add_option("--registration", args->registration,
                  "--depth not registered to --color: kinect-sxga (Kinect 1280x1024 colour beside 640x480 depth, "
                  "as in CloPeMa) or SX,SY,OX,OY: depth pixel = (SX x + OX, SY y + OY) of colour pixel (x, y)");
  sub->add_option("--camera", args->camera,
                  "camera.json of --color's intrinsics [default: Kinect, fx = fy = 525 px per 640 px of width]");
  sub->add_option("--pose", args->pose,
                  "JSON with \"T_world_camera\" (16 numbers, row-major) for RGB-D input: heights above the table "
                  "and world grasp point [default: the support plane is fitted to the depth]");
  sub->add_option("--overlay", args->overlay,
                  "write the overlay PNG (segment boundaries, top region, red grasp point)");
  add_analysis_options(sub, *args);
  add_stereo_options(sub, *args);

  auto run = [args]() -> int {
    const isolation::PileAnalysisOptions options = args->edits.apply(
        args->preset == "diss" ? isolation::PileAnalysisOptions::diss() : isolation::PileAnalysisOptions{});
    if (auto bad = options.validate()) throw Error("isolate options", *bad);
    cv::Mat image;
    const isolation::PileAnalysis a = analyse_input(*args, options, image);
    if (!args->overlay.empty()) core::write_image(args->overlay, isolation::draw_pile_analysis(image, a));
    json out = isolation::pile_analysis_json(a);
    out["preset"] = args->preset;
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  };
  return {sub, run};
}

}  // namespace clothsense::app

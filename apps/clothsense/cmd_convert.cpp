// clothsense convert: a frame → point cloud PLY + false-colour depth PNG with a legend, and a summary.

#include <cstdio>
#include <filesystem>
#include <optional>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/depth_colormap.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/core/ply.hpp"
#include "clothsense/core/point_cloud.hpp"
#include "command.hpp"

namespace clothsense::app {

namespace {
struct ConvertArgs {
  std::string input;
  std::string color, depth, camera, registration;
  std::string out;
  int index = 0;
  double depth_scale = 0;  // 0 = from camera.json / layout default
  bool ascii = false;
};
}  // namespace

Command register_convert(CLI::App& app) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* sub = app.add_subcommand(
      "convert",
      "Convert one RGB-D frame to a coloured point cloud (PLY) and a false-colour depth image (PNG).\n"
      "The frame is frame --index of a folder (our NNNNNN.color.png/NNNNNN.depth.png + camera.json layout,\n"
      "a TUM RGB-D folder, or a folder with a .match file), or a pair given by --color and --depth.\n"
      "Writes OUT/<stem>.cloud.ply and OUT/<stem>.depth_vis.png (legend in metres),\n"
      "and prints the image size, the fraction of pixels with depth and the depth range.");
  sub->add_option("input", args->input, "frame folder (any supported layout)");
  sub->add_option("--index", args->index, "frame number in the folder (0-based position)")->check(in_range(0, 999999));
  sub->add_option("--color", args->color, "colour image of a single frame pair");
  sub->add_option("--depth", args->depth, "16-bit depth PNG of a single frame pair");
  sub->add_option("--camera", args->camera, "camera.json with the intrinsics (default: the folder's, else Kinect 525 px)");
  sub->add_option("--registration", args->registration,
                  "--depth not registered to --color: kinect-sxga (Kinect 1280x1024 colour beside 640x480 depth, as\n"
                  "in CloPeMa) or SX,SY,OX,OY: depth pixel = (SX x + OX, SY y + OY) of colour pixel (x, y); the depth\n"
                  "is resampled into the colour image (intrinsics: --camera's, else Kinect 525 px per 640 px of width)");
  sub->add_option("--depth-scale", args->depth_scale, "depth units per metre (default: camera.json's, 5000 for TUM, else 1000)")
      ->check(in_range(0, 1000000.0, true));
  sub->add_option("--out", args->out, "output folder (created if needed)")->required();
  sub->add_flag("--ascii", args->ascii, "write ASCII PLY instead of binary little-endian");

  auto run = [args]() -> int {
    const bool pair = !args->color.empty() || !args->depth.empty();
    if (pair && !args->input.empty()) throw Error("convert", "give either a folder or --color/--depth, not both");
    if (pair && (args->color.empty() || args->depth.empty())) throw Error("convert", "--color and --depth go together");
    if (!pair && args->input.empty()) throw Error("convert", "no input: give a frame folder or --color and --depth");
    if (!pair && !args->registration.empty()) throw Error("convert", "--registration is for --color/--depth");

    std::optional<core::CameraInfo> info;
    if (!args->camera.empty()) info = core::read_camera_json(args->camera);
    core::RgbdFrame frame;
    std::string stem;
    if (pair && !args->registration.empty()) {
      frame = read_color_depth_files(args->color, args->depth, args->depth_scale > 0 ? args->depth_scale : 1000.0,
                                     args->registration, args->camera, "convert");
      stem = std::filesystem::path(args->depth).stem().string();
    } else if (pair) {
      core::CameraInfo ci = info.value_or(core::CameraInfo{});
      if (args->depth_scale > 0) ci.depth_scale = args->depth_scale;
      frame = core::read_frame_pair(args->color, args->depth, ci.camera, ci.depth_scale);
      stem = std::filesystem::path(args->depth).stem().string();
    } else {
      core::FrameSequence seq(args->input, info);
      if (args->depth_scale > 0) {
        core::CameraInfo ci = seq.camera_info();
        ci.depth_scale = args->depth_scale;
        seq = core::FrameSequence(args->input, ci);
      }
      frame = seq.read(static_cast<std::size_t>(args->index));
      stem = core::frame_stem(seq.frame_number(static_cast<std::size_t>(args->index)));
    }

    const core::PointCloud cloud = core::back_project(frame);
    const cv::Mat vis = core::colorize_depth(frame.depth_m);
    core::ensure_directory(args->out);
    const std::string ply = (std::filesystem::path(args->out) / (stem + ".cloud.ply")).string();
    const std::string png = (std::filesystem::path(args->out) / (stem + ".depth_vis.png")).string();
    core::write_ply(ply, cloud, args->ascii ? core::PlyFormat::kAscii : core::PlyFormat::kBinaryLittleEndian);
    core::write_image(png, vis);

    double lo = 0, hi = 0;
    const cv::Mat valid = frame.depth_m > 0;
    if (!cloud.empty()) cv::minMaxLoc(frame.depth_m, &lo, &hi, nullptr, nullptr, valid);
    std::printf("size %dx%d\nvalid depth %.1f%%\nrange %.3f .. %.3f m\npoints %zu\nwrote %s\nwrote %s\n",
                frame.depth_m.cols, frame.depth_m.rows, 100.0 * core::valid_depth_fraction(frame.depth_m), lo, hi,
                cloud.size(), ply.c_str(), png.c_str());
    return 0;
  };
  return {sub, run};
}

}  // namespace clothsense::app

// clothsense.isolate: the top item of a pile and its grasp point [Diss §3.2], from a stereo pair or an RGB-D frame.

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/isolation/pile_analysis.hpp"
#include "clothsense/isolation/pile_analysis_json.hpp"
#include "clothsense/stereo/stereo_calibration.hpp"

namespace clothsense::python {

namespace {

using isolation::PileAnalysisOptions;

/// The analysis as `clothsense isolate` prints it, with the top region's mask and optionally the overlay picture.
py::dict analysis_dict(const isolation::PileAnalysis& a, const cv::Mat& image, bool overlay) {
  py::dict d = to_python(isolation::pile_analysis_json(a));
  if (const auto* top = a.top_region()) {
    const cv::Mat mask = a.segmentation.labels == top->region.label;
    d["top_mask"] = to_numpy(mask);
  } else {
    d["top_mask"] = py::none();
  }
  d["labels"] = to_numpy(a.segmentation.labels);
  if (overlay) d["overlay"] = to_numpy(isolation::draw_pile_analysis(image, a));
  return d;
}

std::optional<Eigen::Isometry3d> pose_from(const py::object& T) {
  if (T.is_none()) return std::nullopt;
  const Eigen::Matrix4d M = T.cast<Eigen::Matrix4d>();
  Eigen::Isometry3d iso;
  iso.matrix() = M;
  return iso;
}

void bind_options(py::module_& m) {
  py::class_<PileAnalysisOptions>(m, "Options",
                                  "isolation::PileAnalysisOptions. Options(): the best method measured (clearance "
                                  "guard, texture threshold, RGB-D foreground above the support plane); "
                                  "Options.diss(): [Diss §3.2] exactly.")
      .def(py::init<>())
      .def_static("diss", &PileAnalysisOptions::diss, "[Diss §3.2]'s method exactly (the --preset diss of the CLI)")
      .def_property(
          "foreground",
          [](const PileAnalysisOptions& o) { return std::string(o.support.enabled ? "plane" : "border"); },
          [](PileAnalysisOptions& o, const std::string& v) {
            if (v != "plane" && v != "border") throw Error("isolate options", "foreground must be plane or border, got '" + v + "'");
            o.support.enabled = v == "plane";
          },
          "RGB-D foreground: 'plane' = segments above the support plane (default), 'border' = segments off the "
          "image border ([Diss §3.2.1])")
      .def_property(
          "min_height_m", [](const PileAnalysisOptions& o) { return o.support.min_height_m; },
          [](PileAnalysisOptions& o, double v) { o.support.min_height_m = v; },
          "plane foreground: a pixel this far above the support plane is on the pile [m]")
      .def_property(
          "plane_min_region_fraction", [](const PileAnalysisOptions& o) { return o.support.min_region_fraction; },
          [](PileAnalysisOptions& o, double v) { o.support.min_region_fraction = v; },
          "plane foreground: smallest ranked region, fraction of the image")
      .def_property(
          "plane_min_clearance_m", [](const PileAnalysisOptions& o) { return o.support.min_clearance_m; },
          [](PileAnalysisOptions& o, double v) { o.support.min_clearance_m = v; },
          "plane foreground: ranked regions hold a disc of this radius around the grasp point [m]")
      .def_property(
          "k", [](const PileAnalysisOptions& o) { return o.segmentation.k_reference; },
          [](PileAnalysisOptions& o, double k) { o.segmentation.k_reference = k; },
          "segmentation scale k at 320x240 [Diss §3.2.1: 500]")
      .def_property(
          "segmentation_width", [](const PileAnalysisOptions& o) { return o.segmentation.max_processing_width; },
          [](PileAnalysisOptions& o, int w) { o.segmentation.max_processing_width = w; },
          "shrink wider images to this width before segmenting; 0 = never")
      .def_readwrite("min_region_fraction", &PileAnalysisOptions::min_region_fraction,
                     "smallest ranked region, fraction of the image [Diss §3.2.2: 0.0004]")
      .def_readwrite("min_clearance_px", &PileAnalysisOptions::min_clearance_px,
                     "leave out regions thinner than this [px]; 0 = off ([Diss])")
      .def_property(
          "block_size", [](const PileAnalysisOptions& o) { return o.stereo.block_size; },
          [](PileAnalysisOptions& o, int b) { o.stereo.block_size = b; }, "SAD window side, odd [Diss §3.2.2: 11]")
      .def_property(
          "match_gain", [](const PileAnalysisOptions& o) { return o.stereo.match_gain; },
          [](PileAnalysisOptions& o, bool b) { o.stereo.match_gain = b; }, "scale the right image's gain to the left's")
      .def_property(
          "left_right_check", [](const PileAnalysisOptions& o) { return o.stereo.left_right_check; },
          [](PileAnalysisOptions& o, bool b) { o.stereo.left_right_check = b; }, "keep disparities consistent both ways")
      .def_property(
          "min_texture", [](const PileAnalysisOptions& o) { return o.stereo.min_texture; },
          [](PileAnalysisOptions& o, double t) { o.stereo.min_texture = t; },
          "drop disparities of windows with less texture [grey levels]; 0 = off ([Diss])")
      .def_property(
          "stereo_engine", [](const PileAnalysisOptions& o) { return std::string(stereo::engine_name(o.stereo.engine)); },
          [](PileAnalysisOptions& o, const std::string& name) {
            const auto e = stereo::parse_engine(name);
            if (!e) throw Error("isolate options", "stereo_engine must be sad, bm or sgbm, got '" + name + "'");
            o.stereo.engine = *e;
          },
          "matcher: 'bm' (OpenCV StereoBM: the default and diss), 'sgbm' (OpenCV StereoSGBM), 'sad' (the reference "
          "SAD written here, [Diss §3.2.2] to the letter)")
      .def_property(
          "uniqueness_ratio", [](const PileAnalysisOptions& o) { return o.stereo.uniqueness_ratio; },
          [](PileAnalysisOptions& o, int r) { o.stereo.uniqueness_ratio = r; },
          "bm/sgbm: OpenCV's uniqueness margin [%]; default 15, 0 = off ([Diss])")
      .def_property(
          "speckle_window_px", [](const PileAnalysisOptions& o) { return o.stereo.speckle_window_px; },
          [](PileAnalysisOptions& o, int w) { o.stereo.speckle_window_px = w; },
          "bm/sgbm: remove disparity regions of fewer pixels [px]; default 100, 0 = off ([Diss])");
}

}  // namespace

void bind_isolation(py::module_ m) {
  bind_options(m);
  m.def(
      "rgbd",
      [](const py::array& color, const py::array& depth, const py::object& camera, double depth_scale,
         const py::object& T_world_camera, const PileAnalysisOptions& options, bool overlay) {
        if (auto e = options.validate()) throw Error("isolate options", *e);
        const Frame f = frame_from(color, depth, camera_from(camera), depth_scale);
        const auto pose = pose_from(T_world_camera);
        isolation::PileAnalysis a;
        {
          py::gil_scoped_release release;
          a = isolation::analyze_rgbd_pile(f.frame, pose, options);
        }
        return analysis_dict(a, f.frame.color, overlay);
      },
      py::arg("color"), py::arg("depth"), py::arg("camera"), py::kw_only(), py::arg("depth_scale") = 1000.0,
      py::arg("T_world_camera") = py::none(), py::arg("options") = PileAnalysisOptions{}, py::arg("overlay") = false,
      "Top item of a pile in an RGB-D frame: dict as `clothsense isolate --frame` prints (regions, top, grasp with "
      "pixel, clearance, depth, camera and world point) plus top_mask (uint8, 255 on the top region), labels "
      "(int32 segment ids) and, with overlay=True, the [Diss Fig. 3.20] picture. T_world_camera (4 x 4) gives "
      "heights above the table and the world grasp point; without it the support plane is fitted to the depth "
      "(options.foreground 'plane'). With no top item, 'no_top' says why.");
  m.def(
      "stereo",
      [](const py::array& left, const py::array& right, const std::string& calibration, const PileAnalysisOptions& options,
         bool overlay) {
        if (auto e = options.validate()) throw Error("isolate options", *e);
        const stereo::StereoCalibration calib = stereo::read_stereo_calibration(calibration);
        const Image l = color_from_numpy(left, "left"), r = color_from_numpy(right, "right");
        isolation::PileAnalysis a;
        {
          py::gil_scoped_release release;
          a = isolation::analyze_stereo_pile(l.mat, r.mat, calib, options);
        }
        return analysis_dict(a, l.mat, overlay);
      },
      py::arg("left"), py::arg("right"), py::arg("calibration"), py::kw_only(), py::arg("options") = PileAnalysisOptions{},
      py::arg("overlay") = false,
      "Top item of a pile from a rectified overhead stereo pair (H x W x 3 uint8 BGR each) and the path of its "
      "stereo calibration JSON (docs/formats.md): [Diss §3.2]'s SAD stereo with gain matching and left-right check; "
      "the same dict as rgbd().");
}

}  // namespace clothsense::python

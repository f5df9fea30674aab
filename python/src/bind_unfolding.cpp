// clothsense.unfold: the next pull of [Diss ch. 4]'s two-phase unfolding from a height or depth image.

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>

#include "arrays.hpp"
#include "bindings.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/unfolding/flap_planner.hpp"
#include "clothsense/unfolding/flatness.hpp"
#include "clothsense/unfolding/height_image.hpp"
#include "clothsense/unfolding/plan_overlay.hpp"
#include "clothsense/unfolding/unfold_planner.hpp"

namespace clothsense::python {

namespace {

using unfolding::UnfoldOptions;

py::dict pull_dict(const unfolding::PullAction& a) {
  py::dict d;
  d["grasp_px"] = py::make_tuple(a.grasp_px.x, a.grasp_px.y);
  d["grasp_point_m"] = a.grasp_point_m;
  d["direction_deg"] = a.direction_rad * 180.0 / M_PI;
  d["direction_world"] = a.direction_world;
  d["distance_m"] = a.distance_m;
  d["target_point_m"] = a.target_point_m;
  d["target_px"] = py::make_tuple(a.target_px.x, a.target_px.y);
  d["lift_height_m"] = a.lift_height_m;
  d["toward_centroid"] = a.toward_centroid;
  return d;
}

/// The height image of the call: height_m (H x W metres above the table) with an orthographic pixel size or a camera
/// looking straight down, or a depth image whose table plane is fitted and removed.
unfolding::HeightImage input_image(const py::object& height_m, const py::object& depth, const py::object& camera,
                                   double depth_scale, double pixel_size_m, double camera_height_m) {
  if (height_m.is_none() == depth.is_none()) throw Error("unfold.plan", "give exactly one of height_m and depth");
  if (!height_m.is_none()) {
    const Image h = depth_from_numpy(height_m.cast<py::array>(), 0, "height_m");
    const unfolding::TableView view = camera.is_none()
                                          ? unfolding::TableView::orthographic(h.mat.cols, h.mat.rows, pixel_size_m)
                                          : unfolding::TableView::overhead(camera_from(camera), camera_height_m);
    return unfolding::make_height_image(h.mat.clone(), view);
  }
  if (camera.is_none()) throw Error("unfold.plan", "depth needs the camera");
  const Image d = depth_from_numpy(depth.cast<py::array>(), depth_scale, "depth");
  const core::Camera cam = camera_from(camera);
  if (d.mat.cols != cam.width || d.mat.rows != cam.height) throw Error("unfold.plan", "depth size does not match the camera");
  return unfolding::height_image_from_depth(d.mat.clone(), cam, unfolding::TablePlaneOptions{});
}

}  // namespace

void bind_unfolding(py::module_ m) {
  py::enum_<unfolding::DirectionRule>(m, "DirectionRule", "Step six's rule for pulling away from the centroid [Diss §4.3.6].")
      .value("ALL_CORNERS_ON_PEAK_SURFACE", unfolding::DirectionRule::kAllCornersOnPeakSurface)
      .value("CANDIDATES_ON_PEAK_RIDGE", unfolding::DirectionRule::kCandidatesOnPeakRidge);
  py::enum_<unfolding::Planner>(m, "Planner", "Which planner plans the pulls after phase 1.")
      .value("DISS", unfolding::Planner::kDiss)
      .value("FLAP", unfolding::Planner::kFlap);
  py::class_<UnfoldOptions>(m, "Options", "unfolding::UnfoldOptions: the planner's parameters, [Diss]'s where it gives them.")
      .def(py::init<>())
      .def_static("diss", &UnfoldOptions::diss, "[Diss ch. 4]'s planner: the `diss` preset")
      .def_readwrite("planner", &UnfoldOptions::planner, "FLAP (default, the best measured) or DISS ([Diss §4.3])")
      .def_readwrite("peak_fraction", &UnfoldOptions::peak_fraction, "P_R threshold, fraction of max height [Diss Eq. 4.1]")
      .def_readwrite("discontinuity_th_m", &UnfoldOptions::discontinuity_th_m, "th of B_3x3 / B_5x5 [m] [Diss Eq. 4.2]")
      .def_readwrite("height_smoothing_sigma_px", &UnfoldOptions::height_smoothing_sigma_px,
                     "Gaussian smoothing of E before step three [px]; 0 = none ([Diss])")
      .def_readwrite("corner_match_radius_px", &UnfoldOptions::corner_match_radius_px,
                     "a corner is on C_P when a C_P pixel lies within this radius [px]")
      .def_readwrite("direction_rule", &UnfoldOptions::direction_rule, "step six's rule")
      .def_readwrite("away_distance_m", &UnfoldOptions::away_distance_m, "pull length away from the centroid [m]")
      .def_readwrite("toward_fraction", &UnfoldOptions::toward_fraction,
                     "pull toward the centroid: fraction of the grasp's distance to it")
      .def_readwrite("lift_height_m", &UnfoldOptions::lift_height_m, "lift before the move [m]")
      .def_readwrite("phase1_step_deg", &UnfoldOptions::phase1_step_deg, "phase-1 direction step [deg] [Diss §4.2]")
      .def_readwrite("pc_flat_mu_m", &UnfoldOptions::pc_flat_mu_m, "mu of PC_flat [m] [Diss Eq. 4.4]");

  m.def(
      "plan",
      [](const py::object& height_m, const py::object& depth, const py::object& camera, double depth_scale,
         double pixel_size_m, double camera_height_m, int phase, int direction, std::uint64_t seed,
         const UnfoldOptions& options, bool overlay) {
        if (phase != 1 && phase != 2) throw Error("unfold.plan", "phase must be 1 or 2");
        if (auto e = options.validate()) throw Error("unfold.plan", *e);
        const unfolding::HeightImage image = input_image(height_m, depth, camera, depth_scale, pixel_size_m, camera_height_m);
        unfolding::PlanResult plan;
        {
          py::gil_scoped_release release;
          plan = phase == 1 ? unfolding::plan_phase1(image, direction, options) : unfolding::plan_next(image, seed, options);
        }
        py::dict d;
        d["phase"] = phase;
        d["note"] = plan.note;
        d["pc_flat"] = unfolding::pc_flat(image, options.pc_flat_mu_m);
        d["coverage_m2"] = unfolding::coverage_m2(image);
        d["cloth_pixels"] = plan.analysis.cloth_area_px;
        d["corners"] = plan.analysis.corners.size();
        d["peak_corners"] = plan.analysis.peak_corners.size();
        d["pull"] = plan.action ? py::object(pull_dict(*plan.action)) : py::object(py::none());
        d["cloth_mask"] = to_numpy(image.cloth_mask);
        if (overlay) d["overlay"] = to_numpy(unfolding::draw_plan_overlay(image, plan));
        return d;
      },
      py::kw_only(), py::arg("height_m") = py::none(), py::arg("depth") = py::none(), py::arg("camera") = py::none(),
      py::arg("depth_scale") = 1000.0, py::arg("pixel_size_m") = 0.001, py::arg("camera_height_m") = 1.0,
      py::arg("phase") = 2, py::arg("direction") = 0, py::arg("seed") = 1, py::arg("options") = UnfoldOptions{},
      py::arg("overlay") = false,
      "The next pull of [Diss ch. 4] as a dict: grasp pixel and 3-D point (world: table z = 0, z up), direction "
      "(image angle, 0 = toward the image bottom, counter-clockwise), distance, toward_centroid; pull = None when "
      "there is nothing to grasp (note says why). Input: height_m (H x W float metres above the table; orthographic "
      "top view of pixel_size_m, or a camera looking down from camera_height_m), or depth (uint16 with depth_scale, "
      "or float metres) and its camera, whose table plane is fitted and removed. phase 1 pulls in direction "
      "45 deg * direction [Diss §4.2]; phase 2 [Diss §4.3] chooses among the peak's corners with seed. overlay=True "
      "adds a BGR picture of the plan.");
  m.def(
      "pc_flat",
      [](const py::array& height_m, double mu_m, double pixel_size_m) {
        const Image h = depth_from_numpy(height_m, 0, "height_m");
        return unfolding::pc_flat(
            unfolding::make_height_image(h.mat.clone(), unfolding::TableView::orthographic(h.mat.cols, h.mat.rows, pixel_size_m)),
            mu_m);
      },
      py::arg("height_m"), py::arg("mu_m") = 0.008, py::arg("pixel_size_m") = 0.001,
      "[Diss Eq. 4.4] PC_flat = #{E < mu} / #{E > 0} of a height image (metres).");
}

}  // namespace clothsense::python

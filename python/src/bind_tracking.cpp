// clothsense.track: a garment's triangle mesh tracked through RGB-D video [Diss ch. 5].

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>

#include "arrays.hpp"
#include "bindings.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/tracking/mesh_tracker.hpp"
#include "clothsense/tracking/tracking_mesh.hpp"

namespace clothsense::python {

namespace {

using tracking::TrackerOptions;

/// A started tracker and its mesh's faces.
class Tracker {
 public:
  /// The first frame's garment (its mask, or the cut over the image centre), the mesh generated on it, and the fit
  /// of the mesh to that frame.
  static std::pair<Tracker, tracking::TrackFrameResult> start(const core::RgbdFrame& f0, const cv::Mat& mask,
                                                              const TrackerOptions& o) {
    // As `clothsense track`: the first frame's mu_d is the depth at the image centre (a departure from Diss §5.4.1).
    tracking::TrackerStartOptions start;
    start.mask = mask;
    tracking::TrackerStart started = tracking::MeshTracker::start(f0, o, nullptr, start);
    if (!started.tracker) throw Error("Tracker.start", "no garment found in the first frame (empty mask or no depth on it)");
    Tracker t;
    t.tracker_ = std::make_shared<tracking::MeshTracker>(std::move(*started.tracker));
    t.camera_ = f0.camera;
    return {std::move(t), std::move(started.first)};
  }
  tracking::TrackFrameResult track(const core::RgbdFrame& f, const cv::Mat& mask) {
    return mask.empty() ? tracker_->track(f) : tracker_->track(f, mask);
  }
  const tracking::MeshTracker& tracker() const { return *tracker_; }
  const core::Camera& camera() const { return camera_; }

 private:
  std::shared_ptr<tracking::MeshTracker> tracker_;
  core::Camera camera_;
};

py::array_t<std::int32_t> faces_array(const tracking::TrackingMesh& m) {
  py::array_t<std::int32_t> out({static_cast<py::ssize_t>(m.faces.size()), py::ssize_t{3}});
  auto r = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < m.faces.size(); ++i)
    for (int c = 0; c < 3; ++c) r(static_cast<py::ssize_t>(i), c) = m.faces[i][static_cast<std::size_t>(c)];
  return out;
}

py::dict result_dict(const tracking::TrackFrameResult& r) {
  py::dict d;
  d["vertices"] = points_to_numpy(r.vertices);
  py::array_t<bool> vis(static_cast<py::ssize_t>(r.visible.size()));
  for (std::size_t i = 0; i < r.visible.size(); ++i) vis.mutable_at(static_cast<py::ssize_t>(i)) = r.visible[i] != 0;
  d["visible"] = vis;
  d["mask"] = to_numpy(r.mask);
  d["lost"] = r.lost;
  d["reinitialised"] = r.reinitialised;
  d["iterations"] = r.iterations;
  d["converged"] = r.converged;
  d["correspondences"] = r.correspondences;
  d["boundary_points"] = r.boundary_points;
  d["visible_fraction"] = r.visible_fraction;
  d["energy"] = r.energy;
  return d;
}

cv::Mat optional_mask(const py::object& mask) {
  if (mask.is_none()) return {};
  return mask_from_numpy(mask.cast<py::array>(), "mask").mat > 0;
}

void bind_options(py::module_& m) {
  py::enum_<tracking::CorrespondenceSource>(m, "CorrespondenceSource")
      .value("FEATURES", tracking::CorrespondenceSource::kFeatures)
      .value("FLOW", tracking::CorrespondenceSource::kFlow);
  py::class_<TrackerOptions>(m, "Options",
                             "tracking::TrackerOptions: the best measured by default (S+D+C+B with [Diss §5.5]'s "
                             "weights, optical-flow correspondences, rigid prediction); Options.diss() is [Diss]'s method.")
      .def(py::init<>())
      .def_static("diss", &TrackerOptions::diss, "[Diss ch. 5]'s method: the `diss` preset")
      .def_readwrite("lambda_c", &TrackerOptions::lambda_c, "lambda_C, correspondence weight [Diss §5.5]")
      .def_readwrite("lambda_b", &TrackerOptions::lambda_b, "lambda_B, boundary weight [Diss §5.5]")
      .def_readwrite("lambda_d", &TrackerOptions::lambda_d, "lambda_D, depth weight [Diss §5.5]")
      .def_readwrite("alpha", &TrackerOptions::alpha, "alpha of the semi-implicit scheme [Diss Eq. 5.32]")
      .def_readwrite("stable_alpha", &TrackerOptions::stable_alpha, "raise alpha per frame so the data step stays stable")
      .def_readwrite("max_iterations", &TrackerOptions::max_iterations, "semi-implicit iterations per frame at most")
      .def_readwrite("convergence_m", &TrackerOptions::convergence_m, "stop when no vertex moved more than this [m]")
      .def_readwrite("predict_translation", &TrackerOptions::predict_translation)
      .def_readwrite("predict_rigid", &TrackerOptions::predict_rigid, "rigid prediction (RANSAC + Umeyama) before solving")
      .def_readwrite("correspondence_source", &TrackerOptions::correspondence_source,
                     "FEATURES ([Diss]'s matched features) or FLOW (optical flow of a grid)")
      .def_readwrite("max_features", &TrackerOptions::max_features)
      .def_readwrite("reinitialise", &TrackerOptions::reinitialise, "rebuild from the canonical model after a loss");
}

}  // namespace

void bind_tracking(py::module_ m) {
  bind_options(m);
  py::class_<Tracker>(m, "Tracker",
                      "MeshTracker [Diss ch. 5]: start on a first frame, then track(frame) per frame. Vertices are N x 3 "
                      "float64 in the camera frame [m]; faces M x 3 int32.")
      .def_static(
          "start",
          [](const py::array& color, const py::array& depth, const py::object& camera, double depth_scale,
             const py::object& mask, const TrackerOptions& options) {
            const Frame f = frame_from(color, depth, camera_from(camera), depth_scale);
            const cv::Mat m0 = optional_mask(mask);
            std::pair<Tracker, tracking::TrackFrameResult> started;
            {
              py::gil_scoped_release release;
              started = Tracker::start(f.frame, m0, options);
            }
            return py::make_tuple(std::move(started.first), result_dict(started.second));
          },
          py::arg("color"), py::arg("depth"), py::arg("camera"), py::kw_only(), py::arg("depth_scale") = 1000.0,
          py::arg("mask") = py::none(), py::arg("options") = TrackerOptions{},
          "Segments the garment of the first frame (or takes mask, uint8 non-zero = garment), generates the mesh on it "
          "and fits it: returns (tracker, first result dict).")
      .def(
          "track",
          [](Tracker& t, const py::array& color, const py::array& depth, double depth_scale, const py::object& mask) {
            const Frame f = frame_from(color, depth, t.camera(), depth_scale);
            const cv::Mat m = optional_mask(mask);
            tracking::TrackFrameResult r;
            {
              py::gil_scoped_release release;
              r = t.track(f.frame, m);
            }
            return result_dict(r);
          },
          py::arg("color"), py::arg("depth"), py::kw_only(), py::arg("depth_scale") = 1000.0, py::arg("mask") = py::none(),
          "Tracks one frame: dict with vertices (N x 3), visible (N bool), mask, lost, reinitialised, iterations, ...")
      .def_property_readonly("vertices", [](const Tracker& t) { return points_to_numpy(t.tracker().mesh().vertices); })
      .def_property_readonly("faces", [](const Tracker& t) { return faces_array(t.tracker().mesh()); })
      .def_property_readonly("frames_tracked", [](const Tracker& t) { return t.tracker().frames_tracked(); });
}

}  // namespace clothsense::python

#pragma once
/// NumPy arrays to and from the library's cv::Mat and Eigen types, and the GIL / Ctrl-C plumbing the bindings share.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "clothsense/core/camera.hpp"
#include "clothsense/core/progress.hpp"
#include "clothsense/core/rgbd_frame.hpp"

namespace clothsense::python {

namespace py = pybind11;

/// An image borrowed from a NumPy array: `mat` shares the array's buffer (C-contiguous arrays of the right type) or a
/// converted copy; `keep` holds the buffer alive as long as the Image lives.
struct Image {
  py::object keep;
  cv::Mat mat;
};

/// H×W×3 uint8 (BGR, as cv2) → CV_8UC3. `what` names the argument in errors.
Image color_from_numpy(const py::array& a, const std::string& what);
/// H×W uint8 → CV_8U (a mask or a grey image).
Image mask_from_numpy(const py::array& a, const std::string& what);
/// Depth in metres as CV_32F: float32 metres shared, float64 converted, uint16 divided by `depth_scale` (units per
/// metre).
Image depth_from_numpy(const py::array& a, double depth_scale, const std::string& what);

/// cv::Mat → NumPy array of the same shape and type, owning a reference to the Mat's data (no copy).
py::array to_numpy(const cv::Mat& m);
/// Eigen 3×N (or N×3) → N×3 float64.
py::array_t<double> points_to_numpy(const Eigen::Matrix3Xd& p);

/// A camera from a dict {fx, fy, cx, cy, width, height} or a Camera object.
core::Camera camera_from(const py::object& o);

/// An RGB-D frame borrowed from arrays: colour H×W×3 uint8 BGR, depth H×W (uint16 with depth_scale, or float metres).
struct Frame {
  Image color, depth;
  core::RgbdFrame frame;
};
Frame frame_from(const py::array& color, const py::array& depth, const core::Camera& camera, double depth_scale);

/// JSON → a Python dict/list (through Python's json module).
py::object to_python(const nlohmann::json& j);

/// A progress callback for long calls made without the GIL: it takes the GIL, checks for Ctrl-C and throws
/// py::error_already_set (KeyboardInterrupt) when it was pressed.
core::ProgressFn interruptible();

}  // namespace clothsense::python

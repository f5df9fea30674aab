#include "arrays.hpp"

#include <memory>

#include "clothsense/core/error.hpp"

namespace clothsense::python {

namespace {

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + ")";
}

/// The array as a Mat of `depth` with `channels`: the array's own buffer when C-contiguous, else a contiguous copy
/// (which the Image keeps).
Image wrap(const py::array& a, int depth, int channels, const std::string& what) {
  py::array c = py::array::ensure(a, py::array::c_style);
  if (!c) throw Error(what, "not an array");
  const int rows = static_cast<int>(c.shape(0)), cols = static_cast<int>(c.shape(1));
  if (rows <= 0 || cols <= 0) throw Error(what, "empty array " + shape_text(a));
  Image im;
  im.mat = cv::Mat(rows, cols, CV_MAKETYPE(depth, channels), const_cast<void*>(c.data()));
  im.keep = std::move(c);
  return im;
}

}  // namespace

Image color_from_numpy(const py::array& a, const std::string& what) {
  if (a.ndim() != 3 || a.shape(2) != 3 || !py::isinstance<py::array_t<std::uint8_t>>(a))
    throw Error(what, "expected an H x W x 3 uint8 (BGR) array, got " + shape_text(a) + " " +
                          std::string(py::str(a.dtype())));
  return wrap(a, CV_8U, 3, what);
}

Image mask_from_numpy(const py::array& a, const std::string& what) {
  if (a.ndim() != 2 || !py::isinstance<py::array_t<std::uint8_t>>(a))
    throw Error(what, "expected an H x W uint8 array, got " + shape_text(a) + " " + std::string(py::str(a.dtype())));
  return wrap(a, CV_8U, 1, what);
}

Image depth_from_numpy(const py::array& a, double depth_scale, const std::string& what) {
  if (a.ndim() != 2) throw Error(what, "expected an H x W depth array, got " + shape_text(a));
  if (py::isinstance<py::array_t<std::uint16_t>>(a)) {
    if (!(depth_scale > 0)) throw Error(what, "uint16 depth needs depth_scale > 0 (units per metre)");
    Image im;
    wrap(a, CV_16U, 1, what).mat.convertTo(im.mat, CV_32F, 1.0 / depth_scale);
    return im;
  }
  if (py::isinstance<py::array_t<float>>(a)) return wrap(a, CV_32F, 1, what);
  if (py::isinstance<py::array_t<double>>(a)) {
    Image im;
    wrap(a, CV_64F, 1, what).mat.convertTo(im.mat, CV_32F);
    return im;
  }
  throw Error(what, "depth must be uint16 (with depth_scale) or float32/float64 metres, got " + std::string(py::str(a.dtype())));
}

py::array to_numpy(const cv::Mat& m_in) {
  if (m_in.empty()) return py::array_t<std::uint8_t>(std::vector<py::ssize_t>{0, 0});
  auto* keep = new cv::Mat(m_in.isContinuous() ? m_in : m_in.clone());
  py::capsule owner(keep, [](void* p) { delete static_cast<cv::Mat*>(p); });
  const cv::Mat& m = *keep;
  py::dtype dt;
  switch (m.depth()) {
    case CV_8U: dt = py::dtype::of<std::uint8_t>(); break;
    case CV_8S: dt = py::dtype::of<std::int8_t>(); break;
    case CV_16U: dt = py::dtype::of<std::uint16_t>(); break;
    case CV_16S: dt = py::dtype::of<std::int16_t>(); break;
    case CV_32S: dt = py::dtype::of<std::int32_t>(); break;
    case CV_32F: dt = py::dtype::of<float>(); break;
    case CV_64F: dt = py::dtype::of<double>(); break;
    default: throw Error("to_numpy", "unsupported image type");
  }
  std::vector<py::ssize_t> shape{m.rows, m.cols};
  if (m.channels() > 1) shape.push_back(m.channels());
  return py::array(dt, shape, {}, m.data, owner);
}

py::array_t<double> points_to_numpy(const Eigen::Matrix3Xd& p) {
  py::array_t<double> out({static_cast<py::ssize_t>(p.cols()), py::ssize_t{3}});
  auto r = out.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < p.cols(); ++i)
    for (int c = 0; c < 3; ++c) r(i, c) = p(c, i);
  return out;
}

core::Camera camera_from(const py::object& o) {
  if (py::isinstance<core::Camera>(o)) return o.cast<core::Camera>();
  if (!py::isinstance<py::dict>(o)) throw Error("camera", "expected a Camera or a dict {fx, fy, cx, cy, width, height}");
  const py::dict d = o;
  core::Camera c;
  for (const char* k : {"fx", "fy", "cx", "cy", "width", "height"})
    if (!d.contains(k)) throw Error("camera", std::string("missing field '") + k + "'");
  c.fx = d["fx"].cast<double>();
  c.fy = d["fy"].cast<double>();
  c.cx = d["cx"].cast<double>();
  c.cy = d["cy"].cast<double>();
  c.width = d["width"].cast<int>();
  c.height = d["height"].cast<int>();
  if (auto e = c.validate()) throw Error("camera", *e);
  return c;
}

Frame frame_from(const py::array& color, const py::array& depth, const core::Camera& camera, double depth_scale) {
  Frame f{color_from_numpy(color, "color"), depth_from_numpy(depth, depth_scale, "depth"), {}};
  f.frame.color = f.color.mat;
  f.frame.depth_m = f.depth.mat;
  f.frame.camera = camera;
  f.frame.validate("frame");
  return f;
}

py::object to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

core::ProgressFn interruptible() {
  return [](const core::Progress&) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  };
}

}  // namespace clothsense::python

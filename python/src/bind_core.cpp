// clothsense.Camera, reading frames and depth images.

#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/frame_io.hpp"

namespace clothsense::python {

bool is_diss_preset(const std::string& preset, const char* where) {
  if (preset != "diss" && preset != "default")
    throw Error(where, "preset must be 'default' or 'diss', got '" + preset + "'");
  return preset == "diss";
}

void bind_core(py::module_& m) {
  py::class_<core::Camera>(m, "Camera", "Pinhole camera without distortion: x right, y down, z forward (OpenCV).")
      .def(py::init([](double fx, double fy, double cx, double cy, int width, int height) {
             core::Camera c{fx, fy, cx, cy, width, height};
             if (auto e = c.validate()) throw Error("Camera", *e);
             return c;
           }),
           py::arg("fx") = 525.0, py::arg("fy") = 525.0, py::arg("cx") = 319.5, py::arg("cy") = 239.5,
           py::arg("width") = 640, py::arg("height") = 480)
      .def_readwrite("fx", &core::Camera::fx, "focal length along x [px]")
      .def_readwrite("fy", &core::Camera::fy, "focal length along y [px]")
      .def_readwrite("cx", &core::Camera::cx, "principal point x [px]")
      .def_readwrite("cy", &core::Camera::cy, "principal point y [px]")
      .def_readwrite("width", &core::Camera::width, "image width [px]")
      .def_readwrite("height", &core::Camera::height, "image height [px]")
      .def("__repr__", [](const core::Camera& c) {
        return "Camera(fx=" + std::to_string(c.fx) + ", fy=" + std::to_string(c.fy) + ", cx=" + std::to_string(c.cx) +
               ", cy=" + std::to_string(c.cy) + ", width=" + std::to_string(c.width) + ", height=" +
               std::to_string(c.height) + ")";
      });

  m.def(
      "read_frame",
      [](const std::string& folder, std::size_t index) {
        const core::FrameSequence seq(folder);
        const core::RgbdFrame f = seq.read(index);
        py::dict d;
        d["color"] = to_numpy(f.color);
        d["depth_m"] = to_numpy(f.depth_m);
        d["camera"] = f.camera;
        d["t_s"] = f.t_s;
        d["frames"] = seq.size();
        return d;
      },
      py::arg("folder"), py::arg("index") = 0,
      "Frame `index` of a folder (our NNNNNN.color/depth.png + camera.json layout, TUM RGB-D or an Open3D .match "
      "folder): dict with color (H x W x 3 uint8 BGR), depth_m (H x W float32 metres, 0 = no reading), camera, t_s "
      "and the folder's frame count.");
  m.def(
      "read_camera",
      [](const std::string& path) {
        const core::CameraInfo info = core::read_camera_json(path);
        return py::make_tuple(info.camera, info.depth_scale);
      },
      py::arg("path"), "camera.json → (Camera, depth_scale in units per metre).");
}

}  // namespace clothsense::python

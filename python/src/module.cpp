// The Python module `clothsense`: the skills of [Diss] and the simulated world with NumPy arrays.
// Submodules: isolate, classify, unfold, track, simulate, experiment (one bind_*.cpp each).

#include <pybind11/pybind11.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "clothsense/core/error.hpp"

namespace py = pybind11;

PYBIND11_MODULE(clothsense, m) {
  m.doc() =
      "clothsense: perception of clothing with RGB-D and stereo sensors for laundry robots.\n\n"
      "Arrays: colour H x W x 3 uint8 (BGR, as cv2), depth H x W uint16 with a depth_scale (units per metre)\n"
      "or float32 metres, masks H x W uint8, meshes N x 3 float64 vertices and M x 3 int32 faces.\n"
      "Errors raise clothsense.Error carrying the library's one-line message.";
  static py::exception<clothsense::Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const clothsense::Error& e) {
      error(e.what());
    }
  });
  clothsense::python::bind_core(m);
  clothsense::python::bind_unfolding(m.def_submodule("unfold", "Unfolding a cloth from its height image [Diss ch. 4]."));
  clothsense::python::bind_isolation(m.def_submodule("isolate", "The top item of a pile and where to grasp it [Diss §3.2]."));
  clothsense::python::bind_classification(m.def_submodule("classify", "Hanging and lying clothing classifiers [Diss §3.3-3.6]."));
  clothsense::python::bind_tracking(m.def_submodule("track", "Tracking a garment's mesh in RGB-D video [Diss ch. 5]."));
  clothsense::python::bind_simulation(m.def_submodule("simulate", "The simulated world: garments, scenes, sensors, datasets."));
  clothsense::python::bind_experiments(m.def_submodule("experiment", "The experiments of [Diss], one call each."));
}

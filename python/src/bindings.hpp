#pragma once
/// One function per submodule of the Python module (module.cpp calls them).

#include <pybind11/pybind11.h>

namespace clothsense::python {

void bind_core(pybind11::module_& m);
void bind_unfolding(pybind11::module_ m);
void bind_isolation(pybind11::module_ m);
void bind_classification(pybind11::module_ m);
void bind_tracking(pybind11::module_ m);
void bind_simulation(pybind11::module_ m);
void bind_experiments(pybind11::module_ m);

}  // namespace clothsense::python

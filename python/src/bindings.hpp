#pragma once
/// One function per submodule of the Python module (module.cpp calls them).

#include <pybind11/pybind11.h>

#include <string>

namespace clothsense::python {

/// `preset` of a skill: true for "diss" ([Diss]'s method), false for "default" (the best measured); anything else
/// throws clothsense::Error naming `where`.
bool is_diss_preset(const std::string& preset, const char* where);

void bind_core(pybind11::module_& m);
void bind_unfolding(pybind11::module_ m);
void bind_isolation(pybind11::module_ m);
void bind_classification(pybind11::module_ m);
void bind_tracking(pybind11::module_ m);
void bind_simulation(pybind11::module_ m);
void bind_experiments(pybind11::module_ m);

}  // namespace clothsense::python

// clothsense.experiment: one experiment of [Diss] per call, its results as a dict.

#include <pybind11/stl.h>

#include <filesystem>

#include "arrays.hpp"
#include "bindings.hpp"
#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/experiments/registry.hpp"

namespace clothsense::python {

void bind_experiments(py::module_ m) {
  m.def(
      "names",
      [] {
        std::vector<std::string> names;
        for (const auto& e : experiments::experiment_registry()) names.push_back(e.name);
        return names;
      },
      "The experiments of [Diss], in its order.");
  m.def(
      "run",
      [](const std::string& name, const std::string& out, std::uint64_t seed, bool quick) {
        const experiments::ExperimentEntry* entry = nullptr;
        for (const auto& e : experiments::experiment_registry())
          if (e.name == name) entry = &e;
        if (!entry) throw Error("experiment.run", "unknown experiment '" + name + "'");
        experiments::ExperimentContext ctx;
        ctx.out_dir = out;
        ctx.seed = seed;
        ctx.quick = quick;
        ctx.progress = interruptible();
        {
          py::gil_scoped_release release;
          entry->run(ctx);
        }
        const std::string path = (std::filesystem::path(out) / (name + ".json")).string();
        return to_python(nlohmann::json::parse(core::read_text_file(path)));
      },
      py::arg("name"), py::arg("out"), py::kw_only(), py::arg("seed") = 1, py::arg("quick") = false,
      "Runs experiment `name` (see names()) into folder out (its .json, .md and figures, data cached in out/data) and "
      "returns its JSON report as a dict: experiment, seed, quick, config, results, timing_s. quick=True is the small "
      "version; without it the full [Diss] protocol (hours for some).");
}

}  // namespace clothsense::python

// clothsense.experiment: one experiment of [Diss] per call with its typed options, its results as a dict.

#include <pybind11/stl.h>

#include <filesystem>

#include "arrays.hpp"
#include "bindings.hpp"
#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/task_pool.hpp"
#include "clothsense/experiments/hanging.hpp"
#include "clothsense/experiments/isolation.hpp"
#include "clothsense/experiments/lying.hpp"
#include "clothsense/experiments/pose.hpp"
#include "clothsense/experiments/registry.hpp"
#include "clothsense/experiments/unfolding.hpp"

namespace clothsense::python {

namespace {

namespace ex = experiments;

/// Binds one experiment's option struct (fields by name, as the C++ struct and the CLI flags) and its run function.
template <class Options>
void bind_experiment(py::module_& m, const char* class_name, const char* fn_name, const char* doc,
                     void (*run)(const ex::ExperimentContext&, const Options&), py::class_<Options>& cls) {
  cls.def("__repr__", [class_name](const Options& o) { return std::string(class_name) + "(" + o.to_json().dump() + ")"; });
  m.def(
      fn_name,
      [run, fn_name](const std::string& out, std::uint64_t seed, bool quick, const Options& options, int threads) {
        if (auto e = options.validate()) throw Error(std::string("experiment.") + fn_name, *e);
        core::TaskPool pool(threads);  // throws for threads outside [1, 256]
        ex::ExperimentContext ctx;
        ctx.pool = &pool;
        ctx.out_dir = out;
        ctx.seed = seed;
        ctx.quick = quick;
        ctx.progress = interruptible();
        {
          py::gil_scoped_release release;
          run(ctx, options);
        }
        const std::string path = (std::filesystem::path(out) / (std::string(fn_name) + ".json")).string();
        return to_python(nlohmann::json::parse(core::read_text_file(path)));
      },
      py::arg("out"), py::kw_only(), py::arg("seed") = 1, py::arg("quick") = false, py::arg("options") = Options{},
      py::arg("threads") = 1, doc);
}

}  // namespace

void bind_experiments(py::module_ m) {
  m.def(
      "names",
      [] {
        std::vector<std::string> names;
        for (const auto& e : ex::experiment_registry()) names.push_back(e.name);
        return names;
      },
      "The experiments of [Diss], in its order.");

  py::class_<ex::IsolationExperimentOptions> iso(m, "IsolationOptions");
  iso.def(py::init<>()).def_readwrite("piles", &ex::IsolationExperimentOptions::piles, "piles to clear (None = 20, 2 quick)");
  bind_experiment(m, "IsolationOptions", "isolation", "[Diss §3.2, §3.4, Fig. 3.20]: simulated piles taken apart.",
                  &ex::run_isolation_experiment, iso);
  py::class_<ex::HangingExperimentOptions> hang(m, "HangingOptions");
  hang.def(py::init<>())
      .def_readwrite("data", &ex::HangingExperimentOptions::data, "an existing hanging dataset folder ('' = generate)")
      .def_readwrite("items", &ex::HangingExperimentOptions::items, "items per category (None = 5 as [Diss])")
      .def_readwrite("grasps", &ex::HangingExperimentOptions::grasps, "grasps per item (None = 10 as [Diss])");
  bind_experiment(m, "HangingOptions", "hanging", "[Diss §3.5, Figs. 3.21-3.24, Table 3.3]: hanging classification.",
                  &ex::run_hanging_experiment, hang);
  py::class_<ex::LyingExperimentOptions> lying(m, "LyingOptions");
  lying.def(py::init<>())
      .def_readwrite("articles", &ex::LyingExperimentOptions::articles, "articles (None = 202 as [Diss Table 3.1])")
      .def_readwrite("instances", &ex::LyingExperimentOptions::instances, "instances per article (None = 5 as [Diss])");
  bind_experiment(m, "LyingOptions", "lying", "[Diss §3.6, Tables 3.4-3.9]: lying classification, 5-fold article-disjoint.",
                  &ex::run_lying_experiment, lying);
  py::class_<ex::UnfoldingExperimentOptions> unf(m, "UnfoldingOptions");
  unf.def(py::init<>())
      .def_readwrite("starts", &ex::UnfoldingExperimentOptions::starts, "seeded starts per start type (None = 20, 2 quick)")
      .def_readwrite("max_pulls", &ex::UnfoldingExperimentOptions::max_pulls, "pull limit (None = 100, 10 quick)")
      .def_readwrite("cloths", &ex::UnfoldingExperimentOptions::cloths,
                     "beyond [Diss]: washcloth,towel,tshirt (comma list) or all; '' = [Diss]'s washcloth protocol");
  bind_experiment(m, "UnfoldingOptions", "unfolding", "[Diss §4.4, Figs. 4.6-4.11]: two-phase unfolding of a washcloth.",
                  &ex::run_unfolding_experiment, unf);
  py::class_<ex::PoseExperimentOptions> pose(m, "PoseOptions");
  pose.def(py::init<>())
      .def_readwrite("articles", &ex::PoseExperimentOptions::articles, "track-dataset articles (0 = 12 as [Diss], 2 quick)")
      .def_readwrite("motion", &ex::PoseExperimentOptions::motion, "only the sequences of this motion ('' = all)")
      .def_readwrite("frame_log", &ex::PoseExperimentOptions::frame_log, "per-frame diagnostics into OUT/pose_frames");
  bind_experiment(m, "PoseOptions", "pose", "[Diss §5.5.6, Table 5.1]: mesh tracking of held garments.",
                  &ex::run_pose_experiment, pose);
  m.def(
      "run",
      [m](const std::string& name, const std::string& out, std::uint64_t seed, bool quick) {
        bool known = false;
        for (const auto& e : ex::experiment_registry()) known = known || e.name == name;
        if (!known) throw Error("experiment.run", "unknown experiment '" + name + "'");
        return m.attr(name.c_str())(out, py::arg("seed") = seed, py::arg("quick") = quick);
      },
      py::arg("name"), py::arg("out"), py::kw_only(), py::arg("seed") = 1, py::arg("quick") = false,
      "Runs experiment `name` (see names()) with its default options into folder out (its .json, .md and figures, "
      "data cached in out/data) and returns its JSON report as a dict: experiment, seed, quick, config, results, "
      "timing_s. quick=True is the small version; without it the full [Diss] protocol (hours for some). For options, "
      "call the experiment's own function, e.g. experiment.lying(out, quick=True, options=LyingOptions()).");
}

}  // namespace clothsense::python

#pragma once
/// \file demo_page.hpp
/// report.json and index.html of `clothsense demo` (demo.hpp) from the gathered run (demo_stages.hpp).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "clothsense/demo/demo.hpp"
#include "demo_stages.hpp"

namespace clothsense::demo {

/// Every figure of the run (no wall times: run_demo adds them under "timing_s").
nlohmann::json report_json(const DemoRun& run, const std::vector<DemoItem>& items);

/// The self-contained page (report::HtmlPage): the same figures as `report` (report.json's content, timings
/// included), with the images inline. A small script sets body[data-images-rendered] to the number of images the
/// browser decoded (naturalWidth > 0) once the page has loaded, for the browser test.
std::string render_page(const DemoRun& run, const std::vector<DemoItem>& items, const nlohmann::json& report);

}  // namespace clothsense::demo

#pragma once
/// \file report.hpp
/// What every experiment driver writes (DESIGN.md, "CLI"): DIR/<name>.json with the stable keys
/// `experiment`, `seed`, `quick`, `config`, `results`, `timing_s`; DIR/<name>.md, a Markdown report
/// a person reads; and its figures as PNG files beside them.

#include <chrono>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "clothsense/core/progress.hpp"

namespace clothsense::experiments {

/// What the CLI hands an experiment driver.
struct ExperimentContext {
  std::string out_dir;        ///< created if needed
  std::uint64_t seed = 1;     ///< every random choice of the experiment derives from it
  bool quick = false;         ///< the small version tests and CI run; false = the full [Diss] protocol
  core::ProgressFn progress;  ///< may be empty
  /// Values of the experiment's own extra options (ExperimentEntry::options), by option name; an
  /// absent name means "the experiment's default".
  std::map<std::string, std::string> options;
};

class Report {
 public:
  /// Starts the clock. `name` is the experiment's name and the stem of its files.
  Report(std::string name, const ExperimentContext& ctx);

  nlohmann::json config = nlohmann::json::object();   ///< the settings the run used
  nlohmann::json results = nlohmann::json::object();  ///< the keys the experiment's issue names

  /// Appends Markdown text (a paragraph, a table) to the report, followed by a blank line.
  void add_markdown(const std::string& text);
  /// Writes `bgr` as DIR/<file_name> (PNG) atomically and adds it to the report with a caption.
  void add_figure(const std::string& file_name, const cv::Mat& bgr, const std::string& caption);
  /// Records the wall time of one stage under timing_s.<stage>.
  void add_timing(const std::string& stage, double seconds);
  /// Writes DIR/<name>.json and DIR/<name>.md atomically. timing_s.total = wall time since construction.
  void write();

  const std::string& name() const { return name_; }
  const std::string& out_dir() const { return ctx_.out_dir; }

 private:
  std::string name_;
  ExperimentContext ctx_;
  std::chrono::steady_clock::time_point start_;
  std::string markdown_;
  nlohmann::json timing_ = nlohmann::json::object();
};

/// A Markdown table; every row must have as many cells as the header (else clothsense::Error).
std::string markdown_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);
/// 0.6283 → "62.8%"; NaN → "n/a".
std::string percent(double fraction, int decimals = 1);
/// A number with fixed decimals; NaN → "n/a".
std::string fixed(double value, int decimals = 2);
/// DIR/data/<kind>, created if needed: where an experiment caches the data it generates, so a second
/// run reuses it.
std::string data_dir(const ExperimentContext& ctx, const std::string& kind);

/// The whole-number extra option `name` of ctx.options (ExperimentEntry::options), or `fallback` when it
/// is absent. Throws clothsense::Error naming the experiment and the flag when it is not a whole number in
/// [lo, hi].
int option_int(const ExperimentContext& ctx, const std::string& experiment, const std::string& name, int fallback, int lo,
               int hi);

/// Seconds since `start` (steady clock), for add_timing.
double seconds_since(std::chrono::steady_clock::time_point start);

}  // namespace clothsense::experiments

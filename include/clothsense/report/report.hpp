#pragma once
/// \file report.hpp
/// What every experiment driver writes (DESIGN.md, "CLI"): DIR/<name>.json with the stable keys
/// `experiment`, `seed`, `quick`, `config`, `results`, `timing_s`; DIR/<name>.md, a Markdown report
/// a person reads; and its figures as PNG files beside them.

#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

namespace clothsense::report {

/// The run a report describes: where it goes, its seed and size, and the options it ran with.
struct RunInfo {
  std::string out_dir;                                ///< created if needed
  std::uint64_t seed = 1;                             ///< written as the JSON's `seed`
  bool quick = false;                                 ///< written as the JSON's `quick`
  nlohmann::json options = nlohmann::json::object();  ///< the JSON's `options`: the run's own options
  /// The options given beside --out/--seed/--quick, as flags (" --articles 3"); the Markdown header names
  /// them (a reduced protocol) instead of "full protocol". Empty = none given.
  std::string flags;
};

class Report {
 public:
  /// Starts the clock. `name` is the experiment's name and the stem of its files.
  Report(std::string name, RunInfo run);

  nlohmann::json config = nlohmann::json::object();   ///< the settings the run used
  nlohmann::json results = nlohmann::json::object();  ///< the keys the experiment's issue names

  /// Appends Markdown text (a paragraph, a table) to the report, followed by a blank line.
  void add_markdown(const std::string& text);
  /// Adds `bgr` to the report with a caption; write() writes it as DIR/<file_name> (PNG).
  void add_figure(const std::string& file_name, const cv::Mat& bgr, const std::string& caption);
  /// Records the wall time of one stage under timing_s.<stage>.
  void add_timing(const std::string& stage, double seconds);
  /// Creates DIR if needed and writes the figures, DIR/<name>.json and DIR/<name>.md, each atomically; nothing is
  /// written before this call. timing_s.total = wall time since construction.
  void write();

  const std::string& name() const { return name_; }
  const std::string& out_dir() const { return run_.out_dir; }

 private:
  std::string name_;
  RunInfo run_;
  std::chrono::steady_clock::time_point start_;
  std::string markdown_;
  nlohmann::json timing_ = nlohmann::json::object();
  std::vector<std::pair<std::string, std::vector<unsigned char>>> figures_;  // file name, PNG bytes
};

/// A Markdown table; every row must have as many cells as the header (else clothsense::Error).
std::string markdown_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);
/// 0.6283 → "62.8%"; NaN → "n/a".
std::string percent(double fraction, int decimals = 1);
/// A number with fixed decimals; NaN → "n/a".
std::string fixed(double value, int decimals = 2);
/// Seconds since `start` (steady clock), for add_timing.
double seconds_since(std::chrono::steady_clock::time_point start);

}  // namespace clothsense::report

#include "clothsense/report/report.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"

namespace fs = std::filesystem;

namespace clothsense::report {

Report::Report(std::string name, RunInfo run)
    : name_(std::move(name)), run_(std::move(run)), start_(std::chrono::steady_clock::now()) {
  if (run_.out_dir.empty()) throw Error("experiment " + name_, "no output folder given");
}

void Report::add_markdown(const std::string& text) {
  markdown_ += text;
  if (!text.empty() && text.back() != '\n') markdown_ += '\n';
  markdown_ += '\n';
}

void Report::add_figure(const std::string& file_name, const cv::Mat& bgr, const std::string& caption) {
  if (bgr.empty()) throw Error("experiment " + name_, "figure " + file_name + " is an empty image");
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", bgr, png)) throw Error("experiment " + name_, "cannot encode figure " + file_name);
  figures_.emplace_back(file_name, std::move(png));
  add_markdown("![" + caption + "](" + file_name + ")\n\n*" + caption + "*");
}

void Report::add_timing(const std::string& stage, double seconds) { timing_[stage] = seconds; }

void Report::write() {
  nlohmann::json timing = timing_;
  timing["total"] = seconds_since(start_);
  const nlohmann::json j = {{"experiment", name_}, {"seed", run_.seed}, {"quick", run_.quick},
                            {"options", run_.options}, {"config", config},    {"results", results}, {"timing_s", timing}};
  const fs::path dir(run_.out_dir);
  // Nothing is written before the report is complete: a failed run leaves no figure and no empty folder.
  core::ensure_directory(run_.out_dir);
  for (const auto& [file_name, png] : figures_)
    core::write_text_file((dir / file_name).string(), std::string(png.begin(), png.end()));
  core::write_text_file((dir / (name_ + ".json")).string(), j.dump(2) + "\n");
  std::string md = "# Experiment: " + name_ + "\n\n";
  // Extra options change the protocol: name them instead of "full protocol".
  const std::string& options = run_.flags;
  md += std::string("Seed ") + std::to_string(run_.seed) +
        (run_.quick ? ", quick run" : options.empty() ? ", full protocol" : ", with" + options) + ", " +
        fixed(timing["total"].get<double>(), 1) + " s.\n\n";
  md += markdown_;
  core::write_text_file((dir / (name_ + ".md")).string(), md);
}

std::string markdown_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  if (header.empty()) throw Error("markdown_table", "empty header");
  std::string s = "|";
  for (const auto& h : header) s += " " + h + " |";
  s += "\n|";
  for (std::size_t i = 0; i < header.size(); ++i) s += i == 0 ? " :--- |" : " ---: |";
  s += "\n";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].size() != header.size())
      throw Error("markdown_table", "row " + std::to_string(r) + " has " + std::to_string(rows[r].size()) +
                                        " cells for " + std::to_string(header.size()) + " columns");
    s += "|";
    for (const auto& c : rows[r]) s += " " + c + " |";
    s += "\n";
  }
  return s;
}

std::string fixed(double value, int decimals) {
  if (std::isnan(value)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

std::string percent(double fraction, int decimals) {
  if (std::isnan(fraction)) return "n/a";
  return fixed(100.0 * fraction, decimals) + "%";
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace clothsense::report

#pragma once
/// \file plot.hpp
/// Figures for experiment reports, drawn with OpenCV into BGR images (no plotting library in
/// Debian's C++ world that we would rather depend on).

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace clothsense::report {

/// Grouped bars: one group per x tick, one bar per series in each group.
struct BarChart {
  std::string title, y_label;
  std::vector<std::string> groups;          ///< x ticks
  std::vector<std::string> series;          ///< legend entries
  std::vector<std::vector<double>> values;  ///< [series][group]
  double y_max = 0;                         ///< 0 = automatic
};
cv::Mat draw_bar_chart(const BarChart& chart);

struct LineSeries {
  std::string name;
  std::vector<double> x, y;
};
struct LineChart {
  std::string title, x_label, y_label;
  std::vector<LineSeries> series;
  double y_min = 0, y_max = 0;  ///< equal = automatic
};
cv::Mat draw_line_chart(const LineChart& chart);

/// Row-normalised confusion matrix (rows = true class) as a heat map with the values printed.
cv::Mat draw_confusion_matrix(const std::vector<std::string>& labels,
                              const std::vector<std::vector<double>>& row_normalised, const std::string& title);

/// Images side by side, each scaled to `height` (grey images are expanded to BGR), captions below.
cv::Mat image_strip(const std::vector<cv::Mat>& images, const std::vector<std::string>& captions, int height = 240);

}  // namespace clothsense::report

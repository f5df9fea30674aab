#include "clothsense/report/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::report {

namespace {

const cv::Scalar kBlack(0, 0, 0), kGrey(200, 200, 200), kWhite(255, 255, 255);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// A qualitative palette (BGR), distinguishable in print.
cv::Scalar palette(std::size_t i) {
  static const cv::Scalar p[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44},  {40, 39, 214},  {189, 103, 148},
                                 {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};
  return p[i % (sizeof p / sizeof p[0])];
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45, const cv::Scalar& color = kBlack,
          bool centred = false) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, scale, 1, &base);
  if (centred) at.x -= sz.width / 2;
  cv::putText(img, s, at, kFont, scale, color, 1, cv::LINE_AA);
}

// Text ending at the right edge of a strip that is then rotated to read upward next to an axis.
void right_aligned(cv::Mat& strip, const std::string& s, double scale) {
  int base = 0;
  const int w = cv::getTextSize(s, kFont, scale, 1, &base).width;
  text(strip, s, {std::max(0, strip.cols - w - 2), 14}, scale);
}

std::string tick_label(double v) {
  char buf[32];
  if (std::abs(v) >= 100 || v == std::floor(v)) std::snprintf(buf, sizeof buf, "%.0f", v);
  else if (std::abs(v) >= 1) std::snprintf(buf, sizeof buf, "%.1f", v);
  else std::snprintf(buf, sizeof buf, "%.2g", v);
  return buf;
}

// A "nice" step for about n ticks over [lo, hi].
double nice_step(double lo, double hi, int n) {
  const double raw = (hi - lo) / std::max(1, n);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (raw <= m * mag) return m * mag;
  return 10 * mag;
}

struct Axes {
  cv::Rect area;
  double y_lo, y_hi;
  int y_to_px(double y) const {
    return area.y + area.height - static_cast<int>(std::lround((y - y_lo) / (y_hi - y_lo) * area.height));
  }
};

void draw_y_axis(cv::Mat& img, const Axes& ax, const std::string& y_label) {
  const double step = nice_step(ax.y_lo, ax.y_hi, 5);
  for (double v = std::ceil(ax.y_lo / step) * step; v <= ax.y_hi + 1e-9; v += step) {
    const int y = ax.y_to_px(v);
    cv::line(img, {ax.area.x, y}, {ax.area.x + ax.area.width, y}, kGrey, 1);
    text(img, tick_label(v), {ax.area.x - 44, y + 4}, 0.4);
  }
  cv::rectangle(img, ax.area, kBlack, 1);
  // Vertical label, drawn into a strip and rotated.
  if (!y_label.empty()) {
    cv::Mat strip(24, ax.area.height, CV_8UC3, kWhite);
    text(strip, y_label, {strip.cols / 2, 17}, 0.45, kBlack, true);
    cv::Mat rot;
    cv::rotate(strip, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
    rot.copyTo(img(cv::Rect(4, ax.area.y, rot.cols, rot.rows)));
  }
}

void draw_legend(cv::Mat& img, const std::vector<std::string>& names, cv::Point at) {
  int x = at.x;
  for (std::size_t i = 0; i < names.size(); ++i) {
    cv::rectangle(img, cv::Rect(x, at.y - 10, 12, 12), palette(i), cv::FILLED);
    text(img, names[i], {x + 16, at.y}, 0.42);
    int base = 0;
    x += 16 + cv::getTextSize(names[i], kFont, 0.42, 1, &base).width + 18;
    if (x > img.cols - 120 && i + 1 < names.size()) {
      x = at.x;
      at.y += 18;
    }
  }
}

}  // namespace

cv::Mat draw_bar_chart(const BarChart& c) {
  if (c.values.size() != c.series.size()) throw Error("draw_bar_chart", "values must have one row per series");
  for (const auto& row : c.values)
    if (row.size() != c.groups.size()) throw Error("draw_bar_chart", "each series needs one value per group");
  const int n_groups = std::max<int>(1, static_cast<int>(c.groups.size()));
  const int n_series = std::max<int>(1, static_cast<int>(c.series.size()));
  const int group_w = std::max(60, 14 * n_series + 20);
  const int w = std::max(480, 90 + group_w * n_groups + 30), h = 420;
  cv::Mat img(h, w, CV_8UC3, kWhite);
  double y_max = c.y_max;
  if (y_max <= 0) {
    for (const auto& row : c.values)
      for (double v : row)
        if (std::isfinite(v)) y_max = std::max(y_max, v);
    y_max = y_max > 0 ? y_max * 1.1 : 1.0;
  }
  Axes ax{cv::Rect(80, 50, w - 110, h - 150), 0.0, y_max};
  text(img, c.title, {w / 2, 24}, 0.6, kBlack, true);
  draw_y_axis(img, ax, c.y_label);
  for (int g = 0; g < static_cast<int>(c.groups.size()); ++g) {
    const int gx = ax.area.x + g * ax.area.width / n_groups;
    const int gw = ax.area.width / n_groups;
    const int bar_w = std::max(3, (gw - 12) / n_series);
    for (int s = 0; s < static_cast<int>(c.series.size()); ++s) {
      const double v = c.values[static_cast<std::size_t>(s)][static_cast<std::size_t>(g)];
      if (!std::isfinite(v)) continue;
      const int x0 = gx + 6 + s * bar_w;
      const int y0 = ax.y_to_px(std::min(v, y_max));
      cv::rectangle(img, cv::Rect(x0, y0, bar_w - 1, ax.area.y + ax.area.height - y0), palette(static_cast<std::size_t>(s)),
                    cv::FILLED);
    }
    // Tick label, rotated if long.
    const std::string& label = c.groups[static_cast<std::size_t>(g)];
    cv::Mat strip(20, 90, CV_8UC3, kWhite);
    right_aligned(strip, label.substr(0, 14), 0.4);
    cv::Mat rot;
    cv::rotate(strip, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int lx = std::min(w - rot.cols, std::max(0, gx + gw / 2 - rot.cols / 2));
    rot.copyTo(img(cv::Rect(lx, ax.area.y + ax.area.height + 4, rot.cols, std::min(rot.rows, h - (ax.area.y + ax.area.height + 4)))));
  }
  draw_legend(img, c.series, {ax.area.x, 42 - 4});
  return img;
}

cv::Mat draw_line_chart(const LineChart& c) {
  const int w = 640, h = 420;
  cv::Mat img(h, w, CV_8UC3, kWhite);
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  for (const auto& s : c.series) {
    if (s.x.size() != s.y.size()) throw Error("draw_line_chart", "series \"" + s.name + "\" has x and y of different lengths");
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x_lo = std::min(x_lo, s.x[i]);
      x_hi = std::max(x_hi, s.x[i]);
      y_lo = std::min(y_lo, s.y[i]);
      y_hi = std::max(y_hi, s.y[i]);
    }
  }
  if (!std::isfinite(x_lo)) x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;
  if (x_hi <= x_lo) x_hi = x_lo + 1;
  if (c.y_min != c.y_max) {
    y_lo = c.y_min;
    y_hi = c.y_max;
  } else {
    const double pad = (y_hi - y_lo) * 0.05 + 1e-9;
    y_lo -= pad;
    y_hi += pad;
  }
  if (y_hi <= y_lo) y_hi = y_lo + 1;
  Axes ax{cv::Rect(80, 56, w - 110, h - 130), y_lo, y_hi};
  text(img, c.title, {w / 2, 24}, 0.6, kBlack, true);
  draw_y_axis(img, ax, c.y_label);
  auto x_to_px = [&](double x) { return ax.area.x + static_cast<int>(std::lround((x - x_lo) / (x_hi - x_lo) * ax.area.width)); };
  const double xs = nice_step(x_lo, x_hi, 8);
  for (double v = std::ceil(x_lo / xs) * xs; v <= x_hi + 1e-9; v += xs) {
    const int x = x_to_px(v);
    cv::line(img, {x, ax.area.y + ax.area.height}, {x, ax.area.y + ax.area.height + 4}, kBlack);
    text(img, tick_label(v), {x, ax.area.y + ax.area.height + 18}, 0.4, kBlack, true);
  }
  text(img, c.x_label, {ax.area.x + ax.area.width / 2, h - 20}, 0.45, kBlack, true);
  std::vector<std::string> names;
  for (std::size_t k = 0; k < c.series.size(); ++k) {
    const auto& s = c.series[k];
    names.push_back(s.name);
    std::vector<cv::Point> pts;
    for (std::size_t i = 0; i < s.x.size(); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
        pts.emplace_back(x_to_px(s.x[i]), ax.y_to_px(std::clamp(s.y[i], y_lo, y_hi)));
    if (pts.size() >= 2) cv::polylines(img, pts, false, palette(k), 2, cv::LINE_AA);
    for (const auto& p : pts) cv::circle(img, p, 3, palette(k), cv::FILLED, cv::LINE_AA);
  }
  draw_legend(img, names, {ax.area.x, 46});
  return img;
}

cv::Mat draw_confusion_matrix(const std::vector<std::string>& labels, const std::vector<std::vector<double>>& m,
                              const std::string& title) {
  const int n = static_cast<int>(labels.size());
  if (static_cast<int>(m.size()) != n) throw Error("draw_confusion_matrix", "matrix must be square with one row per label");
  for (const auto& row : m)
    if (static_cast<int>(row.size()) != n) throw Error("draw_confusion_matrix", "matrix must be square");
  const int cell = 56, left = 130, top = 60;
  const int w = left + n * cell + 20, h = top + n * cell + 110;
  cv::Mat img(h, std::max(w, 320), CV_8UC3, kWhite);
  text(img, title, {img.cols / 2, 24}, 0.55, kBlack, true);
  text(img, "predicted", {left + n * cell / 2, top - 10}, 0.42, kBlack, true);
  for (int r = 0; r < n; ++r) {
    text(img, labels[static_cast<std::size_t>(r)].substr(0, 16), {6, top + r * cell + cell / 2 + 5}, 0.42);
    for (int c = 0; c < n; ++c) {
      const double v = m[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
      const double t = std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0;
      // White → dark blue.
      const cv::Scalar color(255 - 100 * t, 255 - 200 * t, 255 - 230 * t);
      const cv::Rect rc(left + c * cell, top + r * cell, cell, cell);
      cv::rectangle(img, rc, color, cv::FILLED);
      cv::rectangle(img, rc, kGrey, 1);
      char buf[16];
      std::snprintf(buf, sizeof buf, std::isfinite(v) ? "%.2f" : "-", v);
      text(img, buf, {rc.x + cell / 2, rc.y + cell / 2 + 5}, 0.42, t > 0.55 ? kWhite : kBlack, true);
    }
  }
  for (int c = 0; c < n; ++c) {
    cv::Mat strip(20, 100, CV_8UC3, kWhite);
    right_aligned(strip, labels[static_cast<std::size_t>(c)].substr(0, 16), 0.42);
    cv::Mat rot;
    cv::rotate(strip, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
    rot.copyTo(img(cv::Rect(left + c * cell + cell / 2 - 10, top + n * cell + 4, rot.cols, rot.rows)));
  }
  return img;
}

cv::Mat image_strip(const std::vector<cv::Mat>& images, const std::vector<std::string>& captions, int height) {
  if (images.empty()) throw Error("image_strip", "no images");
  if (!captions.empty() && captions.size() != images.size()) throw Error("image_strip", "one caption per image");
  if (height < 16) throw Error("image_strip", "height too small");
  std::vector<cv::Mat> scaled;
  int total_w = 0;
  for (const cv::Mat& im : images) {
    if (im.empty()) throw Error("image_strip", "empty image");
    cv::Mat bgr;
    if (im.channels() == 1) {
      cv::Mat u8;
      if (im.depth() == CV_8U) u8 = im;
      else cv::normalize(im, u8, 0, 255, cv::NORM_MINMAX, CV_8U);
      cv::cvtColor(u8, bgr, cv::COLOR_GRAY2BGR);
    } else {
      bgr = im;
    }
    cv::Mat s;
    cv::resize(bgr, s, cv::Size(std::max(1, bgr.cols * height / bgr.rows), height), 0, 0, cv::INTER_AREA);
    total_w += s.cols + 6;
    scaled.push_back(s);
  }
  const int caption_h = captions.empty() ? 0 : 26;
  cv::Mat out(height + caption_h + 6, total_w + 6, CV_8UC3, kWhite);
  int x = 6;
  for (std::size_t i = 0; i < scaled.size(); ++i) {
    scaled[i].copyTo(out(cv::Rect(x, 6, scaled[i].cols, height)));
    if (!captions.empty()) text(out, captions[i], {x + scaled[i].cols / 2, height + 24}, 0.45, kBlack, true);
    x += scaled[i].cols + 6;
  }
  return out;
}

}  // namespace clothsense::report

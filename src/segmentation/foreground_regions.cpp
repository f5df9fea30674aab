#include "clothsense/segmentation/foreground_regions.hpp"

#include <algorithm>
#include <climits>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::segmentation {

namespace {
void check_labels(const cv::Mat& labels, const char* where) {
  if (labels.empty()) throw Error(where, "empty label image");
  if (labels.type() != CV_32SC1) throw Error(where, "label image must be CV_32S, got type " + std::to_string(labels.type()));
}
}  // namespace

std::vector<Region> region_statistics(const cv::Mat& labels, int count) {
  check_labels(labels, "region statistics");
  if (count < 0) throw Error("region statistics", "negative label count " + std::to_string(count));
  struct Acc {
    long long n = 0;
    double sx = 0, sy = 0;
    int x0 = INT_MAX, y0 = INT_MAX, x1 = -1, y1 = -1;
    bool border = false;
  };
  std::vector<Acc> acc(static_cast<std::size_t>(count));
  const int last_row = labels.rows - 1, last_col = labels.cols - 1;
  for (int y = 0; y < labels.rows; ++y) {
    const int* row = labels.ptr<int>(y);
    const bool border_row = y == 0 || y == last_row;
    for (int x = 0; x < labels.cols; ++x) {
      const int l = row[x];
      if (l < 0 || l >= count)
        throw Error("region statistics", "label " + std::to_string(l) + " at (" + std::to_string(x) + ", " +
                                             std::to_string(y) + ") outside 0.." + std::to_string(count - 1));
      Acc& a = acc[static_cast<std::size_t>(l)];
      ++a.n;
      a.sx += x;
      a.sy += y;
      a.x0 = std::min(a.x0, x);
      a.x1 = std::max(a.x1, x);
      a.y0 = std::min(a.y0, y);
      a.y1 = std::max(a.y1, y);
      if (border_row || x == 0 || x == last_col) a.border = true;
    }
  }
  std::vector<Region> out(static_cast<std::size_t>(count));
  for (int l = 0; l < count; ++l) {
    const Acc& a = acc[static_cast<std::size_t>(l)];
    Region& r = out[static_cast<std::size_t>(l)];
    r.label = l;
    r.area_px = static_cast<int>(a.n);
    if (a.n > 0) {
      r.bbox = cv::Rect(a.x0, a.y0, a.x1 - a.x0 + 1, a.y1 - a.y0 + 1);
      r.centroid_px = {a.sx / static_cast<double>(a.n), a.sy / static_cast<double>(a.n)};
    }
    r.touches_border = a.border;
  }
  return out;
}

std::vector<Region> foreground_regions(const cv::Mat& labels, int count) {
  // [Diss §3.2.1]: "the foreground regions are determined to be those that do not touch the boundary of the image".
  std::vector<Region> all = region_statistics(labels, count);
  std::vector<Region> fg;
  for (const Region& r : all)
    if (r.area_px > 0 && !r.touches_border) fg.push_back(r);
  return fg;
}

cv::Mat region_mask(const cv::Mat& labels, int label) {
  check_labels(labels, "region mask");
  cv::Mat mask;
  cv::compare(labels, cv::Scalar(label), mask, cv::CMP_EQ);
  return mask;
}

cv::Mat colorize_labels(const cv::Mat& labels, std::uint64_t seed) {
  check_labels(labels, "colorize labels");
  double max_label = 0;
  cv::minMaxLoc(labels, nullptr, &max_label);
  std::vector<cv::Vec3b> colors(static_cast<std::size_t>(std::max(0.0, max_label)) + 1);
  core::Rng rng(seed);
  for (auto& c : colors)
    c = cv::Vec3b(static_cast<uchar>(rng.uniform_int(40, 255)), static_cast<uchar>(rng.uniform_int(40, 255)),
                  static_cast<uchar>(rng.uniform_int(40, 255)));
  cv::Mat out(labels.size(), CV_8UC3);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < labels.cols; ++x) o[x] = l[x] >= 0 ? colors[static_cast<std::size_t>(l[x])] : cv::Vec3b(0, 0, 0);
  }
  return out;
}

void draw_region_boundaries(cv::Mat& bgr, const cv::Mat& labels, const cv::Scalar& color) {
  check_labels(labels, "region boundaries");
  if (bgr.size() != labels.size() || bgr.type() != CV_8UC3)
    throw Error("region boundaries", "image must be BGR of the label image's size");
  const cv::Vec3b c(static_cast<uchar>(color[0]), static_cast<uchar>(color[1]), static_cast<uchar>(color[2]));
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const int* below = y + 1 < labels.rows ? labels.ptr<int>(y + 1) : nullptr;
    cv::Vec3b* o = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < labels.cols; ++x)
      if ((x + 1 < labels.cols && l[x + 1] != l[x]) || (below && below[x] != l[x])) o[x] = c;
  }
}

}  // namespace clothsense::segmentation

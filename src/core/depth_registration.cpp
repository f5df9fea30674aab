#include "clothsense/core/depth_registration.hpp"

#include <cmath>
#include <sstream>
#include <vector>

#include "clothsense/core/error.hpp"

namespace clothsense::core {

DepthRegistration DepthRegistration::kinect_sxga() { return DepthRegistration{0.5, 0.5, -3.0, -18.0}; }

std::optional<DepthRegistration> DepthRegistration::parse(const std::string& text, std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<DepthRegistration> {
    if (error) *error = why;
    return std::nullopt;
  };
  if (text == "kinect-sxga") return kinect_sxga();
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      return fail("'" + item + "' is not a number");
    }
    if (used != item.size()) return fail("'" + item + "' is not a number");
    v.push_back(x);
  }
  if (v.size() != 4) return fail("want kinect-sxga or four numbers SX,SY,OX,OY, got '" + text + "'");
  const DepthRegistration r{v[0], v[1], v[2], v[3]};
  if (auto bad = r.validate()) return fail(*bad);
  return r;
}

std::optional<std::string> DepthRegistration::validate() const {
  for (double x : {scale_x, scale_y, offset_x, offset_y})
    if (!std::isfinite(x)) return "depth registration numbers must be finite";
  if (!(scale_x > 0 && scale_y > 0 && scale_x <= 100 && scale_y <= 100))
    return "depth registration scales must be in (0, 100]";
  return std::nullopt;
}

cv::Mat depth_in_color(const cv::Mat& depth_m, cv::Size color_size, const DepthRegistration& r) {
  if (depth_m.empty() || depth_m.type() != CV_32FC1) throw Error("depth registration", "depth must be non-empty CV_32F");
  if (color_size.width <= 0 || color_size.height <= 0) throw Error("depth registration", "empty colour size");
  if (auto bad = r.validate()) throw Error("depth registration", *bad);
  cv::Mat out(color_size, CV_32F, cv::Scalar(0));
  std::vector<int> column(static_cast<std::size_t>(color_size.width));
  for (int x = 0; x < color_size.width; ++x) column[static_cast<std::size_t>(x)] = static_cast<int>(std::lround(r.scale_x * x + r.offset_x));
  for (int y = 0; y < color_size.height; ++y) {
    const long yd = std::lround(r.scale_y * y + r.offset_y);
    if (yd < 0 || yd >= depth_m.rows) continue;
    const float* d = depth_m.ptr<float>(static_cast<int>(yd));
    float* o = out.ptr<float>(y);
    for (int x = 0; x < color_size.width; ++x) {
      const int xd = column[static_cast<std::size_t>(x)];
      if (xd >= 0 && xd < depth_m.cols) o[x] = d[xd];
    }
  }
  return out;
}

}  // namespace clothsense::core

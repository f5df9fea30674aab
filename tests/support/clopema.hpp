#pragma once
// The annotations of the shared CloPeMa frames (../shared/data/clopema-example/cloA*.yaml): the garment's landmark
// polygon `poly_c` in colour pixels (1280x1024) and the landmarks' names.

#include <fstream>
#include <opencv2/core.hpp>
#include <regex>
#include <string>
#include <vector>

#include "clothsense/core/depth_registration.hpp"

namespace clothsense::test {

struct ClopemaAnnotation {
  std::vector<cv::Point2f> poly_c;  ///< landmark polygon [colour px]
  std::vector<std::string> names;   ///< node_names, one per poly_c point
};

/// The `poly_c` points (`- [x, y]` lines after `poly_c:`) and `node_names` (`- [name]` lines after `node_names:`).
inline ClopemaAnnotation read_clopema_annotation(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  ClopemaAnnotation a;
  enum { kNone, kPoly, kNames } block = kNone;
  const std::regex point(R"(^\s*-\s*\[\s*([-0-9.eE]+)\s*,\s*([-0-9.eE]+)\s*\]\s*$)");
  const std::regex name(R"(^\s*-\s*\[\s*([A-Za-z0-9_-]+)\s*\]\s*$)");
  while (std::getline(in, line)) {
    std::smatch m;
    if (line.rfind("poly_c:", 0) == 0) block = kPoly;
    else if (line.rfind("node_names:", 0) == 0) block = kNames;
    else if (block == kPoly && std::regex_match(line, m, point)) a.poly_c.emplace_back(std::stof(m[1]), std::stof(m[2]));
    else if (block == kNames && std::regex_match(line, m, name)) a.names.push_back(m[1]);
    else block = kNone;
  }
  return a;
}

/// The depth pixel that sees colour pixel `p` under `r` (DepthRegistration's affine map).
inline cv::Point2f colour_to_depth_px(const cv::Point2f& p, const core::DepthRegistration& r) {
  return {static_cast<float>(r.scale_x * p.x + r.offset_x), static_cast<float>(r.scale_y * p.y + r.offset_y)};
}

}  // namespace clothsense::test

#include "clothsense/stereo/stereo_calibration.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/format_version.hpp"
#include "clothsense/core/json_number.hpp"
#include "clothsense/core/pose_json.hpp"
#include "clothsense/stereo/block_matching.hpp"

namespace clothsense::stereo {

using nlohmann::json;

std::optional<std::string> StereoCalibration::validate() const {
  if (auto bad = camera.validate()) return "camera: " + *bad;
  std::ostringstream s;
  if (!(std::isfinite(baseline_m) && baseline_m > 0)) s << "baseline_m must be positive, got " << baseline_m;
  else if (min_disparity < 0) s << "min_disparity must be >= 0, got " << min_disparity;
  else if (num_disparities < 1) s << "num_disparities must be >= 1, got " << num_disparities;
  else if (static_cast<long long>(min_disparity) + num_disparities > kMaxDisparityPx)
    s << "min_disparity + num_disparities must be <= " << kMaxDisparityPx << ", got " << min_disparity << " + "
      << num_disparities;
  else if (T_world_camera && !T_world_camera->matrix().allFinite()) s << "T_world_camera must be finite";
  else if (T_world_camera &&
           !(T_world_camera->linear().transpose() * T_world_camera->linear()).isIdentity(1e-6))
    s << "T_world_camera's rotation is not orthonormal";
  else return std::nullopt;
  return s.str();
}

namespace {
constexpr int kFormatVersion = 1;

template <typename T>
T field(const json& j, const char* name, const std::string& path) {
  if (!j.contains(name)) throw Error(path, std::string("missing field \"") + name + "\"");
  if constexpr (std::is_integral_v<T>) {
    return core::json_integer<T>(j.at(name), path, name);  // get<int>() of 1e300 would be undefined behaviour
  } else {
    try {
      return j.at(name).get<T>();
    } catch (const json::exception&) {
      throw Error(path, std::string("field \"") + name + "\" has the wrong type");
    }
  }
}
}  // namespace

StereoCalibration read_stereo_calibration(const std::string& path) {
  const std::string text = core::read_text_file(path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw Error(path, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw Error(path, "not a JSON object");
  core::check_format_version(j, "format_version", kFormatVersion, path, "stereo calibration");
  if (j.contains("version") && field<int>(j, "version", path) != kFormatVersion)
    throw Error(path, "unsupported stereo calibration version " + j.at("version").dump());
  StereoCalibration c;
  c.camera.fx = field<double>(j, "fx", path);
  c.camera.fy = field<double>(j, "fy", path);
  c.camera.cx = field<double>(j, "cx", path);
  c.camera.cy = field<double>(j, "cy", path);
  c.camera.width = field<int>(j, "width", path);
  c.camera.height = field<int>(j, "height", path);
  c.baseline_m = field<double>(j, "baseline_m", path);
  if (j.contains("min_disparity")) c.min_disparity = field<int>(j, "min_disparity", path);
  if (j.contains("num_disparities")) c.num_disparities = field<int>(j, "num_disparities", path);
  // The pose of the left camera: T_world_camera, or T_world_left as the simulated pile datasets write it.
  for (const char* key : {"T_world_camera", "T_world_left"})
    if (j.contains(key) && !c.T_world_camera) c.T_world_camera = core::pose_from_json(j.at(key), path, key);
  if (auto bad = c.validate()) throw Error(path, *bad);
  return c;
}

void write_stereo_calibration(const std::string& path, const StereoCalibration& c) {
  if (auto bad = c.validate()) throw Error(path, *bad);
  json j;
  j["version"] = kFormatVersion;
  j["fx"] = c.camera.fx;
  j["fy"] = c.camera.fy;
  j["cx"] = c.camera.cx;
  j["cy"] = c.camera.cy;
  j["width"] = c.camera.width;
  j["height"] = c.camera.height;
  j["baseline_m"] = c.baseline_m;
  j["min_disparity"] = c.min_disparity;
  j["num_disparities"] = c.num_disparities;
  if (c.T_world_camera) {
    std::vector<double> m;
    for (int r = 0; r < 4; ++r)
      for (int col = 0; col < 4; ++col) m.push_back(c.T_world_camera->matrix()(r, col));
    j["T_world_camera"] = m;
  }
  core::write_text_file(path, j.dump(2) + "\n");
}

}  // namespace clothsense::stereo

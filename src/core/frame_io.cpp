#include "clothsense/core/frame_io.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <sstream>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/format_version.hpp"
#include "clothsense/core/image_file.hpp"
#include "clothsense/version.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace clothsense::core {

// ---------------------------------------------------------------- camera.json

namespace {
double number_field(const json& j, const char* key, const std::string& path) {
  if (!j.contains(key)) throw Error(path, std::string("missing field \"") + key + "\"");
  if (!j[key].is_number()) throw Error(path, std::string("field \"") + key + "\" is not a number");
  return j[key].get<double>();
}
}  // namespace

CameraInfo read_camera_json(const std::string& path) {
  const std::string text = read_text_file(path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number beyond a double
    throw Error(path, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw Error(path, "expected a JSON object");
  check_format_version(j, "format_version", kFormatVersion, path, "camera.json");
  CameraInfo info;
  Camera& c = info.camera;
  if (j.contains("intrinsic_matrix")) {  // Open3D PinholeCameraIntrinsic, column-major 3x3
    const json& k = j["intrinsic_matrix"];
    if (!k.is_array() || k.size() != 9) throw Error(path, "field \"intrinsic_matrix\" must hold 9 numbers");
    for (const auto& v : k)
      if (!v.is_number()) throw Error(path, "field \"intrinsic_matrix\" must hold 9 numbers");
    c.fx = k[0].get<double>();
    c.fy = k[4].get<double>();
    c.cx = k[6].get<double>();
    c.cy = k[7].get<double>();
  } else {
    c.fx = number_field(j, "fx", path);
    c.fy = number_field(j, "fy", path);
    c.cx = number_field(j, "cx", path);
    c.cy = number_field(j, "cy", path);
  }
  const double w = number_field(j, "width", path), h = number_field(j, "height", path);
  if (w != std::floor(w) || h != std::floor(h)) throw Error(path, "width and height must be integers");
  constexpr double kMaxSidePx = 65535;  // PNG and OpenCV limits are far above any depth camera's
  if (!(w >= 1 && w <= kMaxSidePx && h >= 1 && h <= kMaxSidePx))
    throw Error(path, "width and height must be in 1..65535, got " + json(w).dump() + " x " + json(h).dump());
  c.width = static_cast<int>(w);
  c.height = static_cast<int>(h);
  if (j.contains("depth_scale")) {
    info.depth_scale = number_field(j, "depth_scale", path);
    if (!(info.depth_scale > 0)) throw Error(path, "field \"depth_scale\" must be positive");
  }
  if (auto err = c.validate()) throw Error(path, *err);
  return info;
}

void write_camera_json(const std::string& path, const CameraInfo& info) {
  if (auto err = info.camera.validate()) throw Error(path, *err);
  const Camera& c = info.camera;
  json j = {{"format_version", kFormatVersion},
            {"fx", c.fx},
            {"fy", c.fy},
            {"cx", c.cx},
            {"cy", c.cy},
            {"width", c.width},
            {"height", c.height},
            {"depth_scale", info.depth_scale}};
  write_text_file(path, j.dump(2) + "\n");
}

// ---------------------------------------------------------------- images

cv::Mat read_depth_png(const std::string& path, double depth_scale) {
  const cv::Mat raw = read_image_file(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  if (raw.depth() != CV_16U)
    throw Error(path, "depth must be a 16-bit image, this one is " + std::to_string(8 * raw.elemSize1()) + "-bit");
  if (raw.channels() != 1) throw Error(path, "depth must have one channel, this one has " + std::to_string(raw.channels()));
  check_sensor_image_size(raw, path);
  return depth_to_metres(raw, depth_scale);
}

void write_depth_png(const std::string& path, const cv::Mat& depth_m, double depth_scale) {
  check_depth_m(depth_m, path);
  write_image(path, depth_to_u16(depth_m, depth_scale));
}

cv::Mat read_color_image(const std::string& path) {
  cv::Mat img = read_image_file(path, cv::IMREAD_UNCHANGED);
  if (img.depth() != CV_8U) throw Error(path, "colour must be an 8-bit image");
  check_sensor_image_size(img, path);
  if (img.channels() == 1) cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
  else if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
  else if (img.channels() != 3) throw Error(path, "colour must have 1, 3 or 4 channels");
  return img;
}

RgbdFrame read_frame_pair(const std::string& color_path, const std::string& depth_path, const Camera& camera,
                          double depth_scale, double t_s) {
  RgbdFrame f;
  f.color = read_color_image(color_path);
  f.depth_m = read_depth_png(depth_path, depth_scale);
  f.camera = camera;
  f.t_s = t_s;
  f.validate(color_path + " + " + depth_path);
  return f;
}

// ---------------------------------------------------------------- sequences

std::string frame_stem(int number) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", number);
  return buf;
}

namespace {

// Reads "timestamp path" lines of a TUM list file, skipping comments.
std::vector<std::pair<double, std::string>> read_tum_list(const fs::path& file) {
  std::vector<std::pair<double, std::string>> out;
  std::istringstream in(read_text_file(file.string()));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    double t;
    std::string p;
    if (ls >> t >> p) out.emplace_back(t, p);
  }
  return out;
}

/// One frame's two image files and its time.
struct FrameFiles {
  std::string color, depth;
  double t_s = 0;
  int number = 0;
};

/// Our layout: NNNNNN.color.png + NNNNNN.depth.png, by frame number; t = number / 30 s.
std::vector<FrameFiles> find_our_frames(const fs::path& root) {
  std::map<int, FrameFiles> ours;
  static const std::regex kOurs(R"((\d+)\.(color|depth)\.png)");
  for (const auto& e : fs::directory_iterator(root)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (std::regex_match(name, m, kOurs)) {
      const std::string digits = m[1];
      int number = 0;
      const auto [end, err] = std::from_chars(digits.data(), digits.data() + digits.size(), number);
      if (err != std::errc() || end != digits.data() + digits.size())
        throw Error(e.path().string(), "frame number " + digits + " is out of range");
      FrameFiles& en = ours[number];
      en.number = number;
      (m[2] == "color" ? en.color : en.depth) = e.path().string();
    }
  }
  std::vector<FrameFiles> out;
  for (auto& [n, en] : ours) {
    en.t_s = n / 30.0;
    out.push_back(en);
  }
  return out;
}

void check_our_frames(const std::vector<FrameFiles>& frames, const std::string& dir) {
  for (const FrameFiles& en : frames) {
    if (en.color.empty()) throw Error(dir, "frame " + frame_stem(en.number) + " has depth but no colour image");
    if (en.depth.empty()) throw Error(dir, "frame " + frame_stem(en.number) + " has colour but no depth image");
  }
}

/// TUM RGB-D's association file ("t1 p1 t2 p2" per line, either order); false when there is none.
bool read_tum_associations(const fs::path& root, std::vector<FrameFiles>& out) {
  std::error_code ec;
  for (const char* assoc_name : {"associations.txt", "assoc.txt", "associate.txt"}) {
    const fs::path assoc = root / assoc_name;
    if (!fs::is_regular_file(assoc, ec)) continue;
    std::istringstream in(read_text_file(assoc.string()));
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream ls(line);
      double t1, t2;
      std::string p1, p2;
      if (!(ls >> t1 >> p1 >> t2 >> p2)) throw Error(assoc.string(), "malformed line: " + line);
      FrameFiles en;
      const bool rgb_first = p1.find("rgb") != std::string::npos || p2.find("depth") != std::string::npos;
      en.color = (root / (rgb_first ? p1 : p2)).string();
      en.depth = (root / (rgb_first ? p2 : p1)).string();
      en.t_s = rgb_first ? t1 : t2;
      en.number = static_cast<int>(out.size());
      out.push_back(en);
    }
    return true;
  }
  return false;
}

/// TUM's rgb.txt and depth.txt associated by nearest timestamp within 20 ms, as TUM's associate.py does.
std::vector<FrameFiles> associate_tum_lists(const fs::path& root) {
  std::vector<FrameFiles> out;
  auto rgb = read_tum_list(root / "rgb.txt");
  auto depth = read_tum_list(root / "depth.txt");
  std::sort(depth.begin(), depth.end());
  for (const auto& [t, p] : rgb) {
    auto it = std::lower_bound(depth.begin(), depth.end(), std::make_pair(t, std::string()));
    const std::pair<double, std::string>* best = nullptr;
    if (it != depth.end()) best = &*it;
    if (it != depth.begin() && (!best || std::abs(std::prev(it)->first - t) < std::abs(best->first - t)))
      best = &*std::prev(it);
    if (best && std::abs(best->first - t) <= 0.02)
      out.push_back({(root / p).string(), (root / best->second).string(), t, static_cast<int>(out.size())});
  }
  return out;
}

/// A match file of two image paths per line (Open3D's rgbd.match: "depth/0.png color/0.jpg"); false when there is none.
bool read_match_file(const fs::path& root, std::vector<FrameFiles>& out) {
  for (const auto& e : fs::directory_iterator(root)) {
    if (e.path().extension() != ".match") continue;
    std::istringstream in(read_text_file(e.path().string()));
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string a, b;
      if (!(ls >> a >> b)) continue;
      const bool depth_first = a.find("depth") != std::string::npos;
      out.push_back({(root / (depth_first ? b : a)).string(), (root / (depth_first ? a : b)).string(), out.size() / 30.0,
                     static_cast<int>(out.size())});
    }
    return true;
  }
  return false;
}

/// Intrinsics of a folder without camera.json: `fallback` (TUM's), or Open3D's camera_*.json with fallback's depth scale.
CameraInfo folder_camera(const fs::path& root, CameraInfo fallback) {
  for (const auto& e : fs::directory_iterator(root)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("camera", 0) == 0 && e.path().extension() == ".json") {
      const double scale = fallback.depth_scale;
      fallback = read_camera_json(e.path().string());
      fallback.depth_scale = scale;
      break;
    }
  }
  return fallback;
}

}  // namespace

FrameSequence::FrameSequence(const std::string& dir, std::optional<CameraInfo> camera_override) {
  const fs::path root(dir);
  std::error_code ec;
  if (!fs::is_directory(root, ec)) throw Error(dir, "no such folder");
  const fs::path cam_file = root / "camera.json";
  const bool has_camera = fs::is_regular_file(cam_file, ec);
  auto keep = [this](const std::vector<FrameFiles>& files) {
    for (const FrameFiles& f : files) entries_.push_back({f.color, f.depth, f.t_s, f.number});
  };

  // 1. Our layout.
  const std::vector<FrameFiles> ours = find_our_frames(root);
  if (!ours.empty()) {
    layout_ = Layout::kClothsense;
    if (!camera_override && !has_camera) throw Error(dir, "frames found but camera.json is missing");
    info_ = camera_override ? *camera_override : read_camera_json(cam_file.string());
    check_our_frames(ours, dir);
    keep(ours);
    return;
  }
  // 2. TUM RGB-D (association file, or rgb.txt + depth.txt), or a two-column match file.
  CameraInfo tum_default;
  tum_default.depth_scale = 5000.0;
  std::vector<FrameFiles> files;
  if (read_tum_associations(root, files)) layout_ = Layout::kTum;
  if (files.empty() && fs::is_regular_file(root / "rgb.txt", ec) && fs::is_regular_file(root / "depth.txt", ec)) {
    layout_ = Layout::kTum;
    files = associate_tum_lists(root);
  }
  if (files.empty() && read_match_file(root, files)) {
    layout_ = Layout::kMatchFile;
    tum_default.depth_scale = 1000.0;
  }
  if (files.empty())
    throw Error(dir, "no frames found (expected NNNNNN.color.png/NNNNNN.depth.png, a TUM RGB-D folder, or a .match file)");
  keep(files);
  if (camera_override) info_ = *camera_override;
  else if (has_camera) info_ = read_camera_json(cam_file.string());
  else info_ = folder_camera(root, tum_default);
}

RgbdFrame FrameSequence::read(std::size_t i) const {
  if (i >= entries_.size())
    throw Error("frame " + std::to_string(i), "out of range: the sequence has " + std::to_string(entries_.size()) + " frames");
  const Entry& e = entries_[i];
  return read_frame_pair(e.color, e.depth, info_.camera, info_.depth_scale, e.t_s);
}

std::optional<RgbdFrame> SequenceFrameSource::next() {
  if (next_ >= sequence_.size()) return std::nullopt;
  return sequence_.read(next_++);
}

void write_frame(const std::string& dir, int number, const RgbdFrame& frame, double depth_scale) {
  frame.validate("frame " + std::to_string(number));
  ensure_directory(dir);
  const fs::path root(dir);
  const std::string stem = frame_stem(number);
  if (!fs::exists(root / "camera.json")) write_camera_json((root / "camera.json").string(), {frame.camera, depth_scale});
  write_image((root / (stem + ".color.png")).string(), frame.color);
  write_depth_png((root / (stem + ".depth.png")).string(), frame.depth_m, depth_scale);
}

}  // namespace clothsense::core

#include "clothsense/core/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <vector>

#include "clothsense/core/error.hpp"

namespace fs = std::filesystem;

namespace clothsense::core {

void write_atomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write) {
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(path, "cannot write: folder " + dir.string() + " does not exist");
  if (fs::is_directory(target, ec)) throw Error(path, "cannot write: is a folder (give a file name)");
  const fs::path tmp =
      dir / ("." + target.stem().string() + ".tmp-" + std::to_string(::getpid()) + target.extension().string());
  try {
    write(tmp.string());
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  if (!fs::exists(tmp, ec)) throw Error(path, "cannot write (nothing was written)");
  fs::rename(tmp, target, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(tmp, ec);
    throw Error(path, "cannot write: " + why);
  }
}

void write_text_file(const std::string& path, const std::string& text) {
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw Error(path, std::string("cannot open for writing: ") + std::strerror(errno));
    out << text;
    out.close();
    if (!out) throw Error(path, "write failed");
  });
}

void write_image(const std::string& path, const cv::Mat& image) {
  if (image.empty()) throw Error(path, "refusing to write an empty image");
  // Encoded in memory and written here: cv::imwrite reports an unwritable place as a warning line on stderr.
  std::vector<unsigned char> bytes;
  try {
    if (!cv::imencode(fs::path(path).extension().string(), image, bytes)) throw Error(path, "cannot encode image");
  } catch (const cv::Exception& e) {
    throw Error(path, std::string("cannot encode image: ") + e.err);
  }
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw Error(path, std::string("cannot open for writing: ") + std::strerror(errno));
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw Error(path, std::string("write failed: ") + std::strerror(errno));
  });
}

std::string read_text_file(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw Error(path, "is a folder, not a file");
  if (!fs::is_regular_file(path, ec)) throw Error(path, "no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "cannot open for reading");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void ensure_directory(const std::string& path) {
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_directory(path, ec)) throw Error(path, "exists and is not a folder");
  fs::create_directories(path, ec);
  if (ec) throw Error(path, "cannot create folder: " + ec.message());
}

}  // namespace clothsense::core

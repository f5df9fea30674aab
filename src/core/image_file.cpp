#include "clothsense/core/image_file.hpp"

#include <png.h>
// jpeglib.h needs FILE and size_t declared first.
#include <cstddef>
#include <cstdio>
#include <jpeglib.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "clothsense/core/error.hpp"

namespace clothsense::core {

namespace {

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

std::uint32_t big_endian_u32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}

/// Width and height from a JPEG's first start-of-frame marker; (-1, -1) when none is found.
cv::Size jpeg_size(std::ifstream& in) {
  unsigned char b[8];
  in.seekg(2);
  while (in.read(reinterpret_cast<char*>(b), 4)) {
    if (b[0] != 0xFF) return {-1, -1};
    const int marker = b[1], length = (b[2] << 8) | b[3];
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (!in.read(reinterpret_cast<char*>(b), 5)) return {-1, -1};
      return {(b[3] << 8) | b[4], (b[1] << 8) | b[2]};
    }
    if (length < 2) return {-1, -1};
    in.seekg(length - 2, std::ios::cur);
  }
  return {-1, -1};
}

void check_limits(const cv::Size& s, const std::string& path) {
  if (s.width < 0) return;  // a format whose header we do not read: OpenCV's own limits apply
  if (s.width == 0 || s.height == 0) throw Error(path, "image header gives an empty image");
  if (s.width > kMaxImageSidePx || s.height > kMaxImageSidePx ||
      std::int64_t{s.width} * s.height > kMaxImagePixels)
    throw Error(path, "image of " + std::to_string(s.width) + " x " + std::to_string(s.height) + " px exceeds the limit of " +
                          std::to_string(kMaxImageSidePx) + " px a side and " + std::to_string(kMaxImagePixels) + " px");
}

/// libpng's error handler: keep the message, return to the decoder's setjmp. Warnings are dropped.
void png_error_fn(png_structp png, png_const_charp message) {
  *static_cast<std::string*>(png_get_error_ptr(png)) = message ? message : "unknown libpng error";
  std::longjmp(png_jmpbuf(png), 1);
}
void png_warning_fn(png_structp, png_const_charp) {}

struct PngReader {
  FILE* file = nullptr;
  png_structp png = nullptr;
  png_infop info = nullptr;
  std::string error;
  ~PngReader() {
    if (png) png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    if (file) std::fclose(file);
  }
};

/// libpng transforms that give what cv::imread(flags) gives: BGR order, palettes and low bit depths expanded, 16 bits
/// kept only with IMREAD_UNCHANGED / IMREAD_ANYDEPTH (else the high byte, as OpenCV's png_set_strip_16), alpha only
/// with IMREAD_UNCHANGED, grey only where the flags allow it.
void set_transforms(png_structp png, png_infop info, int flags) {
  const int color_type = png_get_color_type(png, info), bit_depth = png_get_bit_depth(png, info);
  const bool unchanged = flags == cv::IMREAD_UNCHANGED;
  const bool any_depth = unchanged || (flags & cv::IMREAD_ANYDEPTH);
  const bool any_color = unchanged || (flags & cv::IMREAD_ANYCOLOR);
  const bool gray = flags == cv::IMREAD_GRAYSCALE;
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color_type == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (bit_depth == 16) {
    if (any_depth) png_set_swap(png);  // little-endian CV_16U
    else png_set_strip_16(png);
  }
  const bool is_gray = color_type == PNG_COLOR_TYPE_GRAY || color_type == PNG_COLOR_TYPE_GRAY_ALPHA;
  if (!unchanged) png_set_strip_alpha(png);
  if (gray && !is_gray) png_set_rgb_to_gray(png, 1, 0.299, 0.587);
  if (!gray && !any_color && is_gray) png_set_gray_to_rgb(png);
  if (unchanged && color_type == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
  png_set_bgr(png);
}

cv::Mat decode_png(const std::string& path, int flags) {
  PngReader r;
  r.file = std::fopen(path.c_str(), "rb");
  if (!r.file) throw Error(path, "cannot open");
  r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &r.error, png_error_fn, png_warning_fn);
  if (!r.png) throw Error(path, "cannot start the PNG decoder");
  r.info = png_create_info_struct(r.png);
  if (!r.info) throw Error(path, "cannot start the PNG decoder");
  cv::Mat img;
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(r.png))) throw Error(path, "corrupt or truncated PNG (" + r.error + ")");
  png_init_io(r.png, r.file);
  png_read_info(r.png, r.info);
  const png_uint_32 w = png_get_image_width(r.png, r.info), h = png_get_image_height(r.png, r.info);
  set_transforms(r.png, r.info, flags);
  png_read_update_info(r.png, r.info);
  const int depth = png_get_bit_depth(r.png, r.info) == 16 ? CV_16U : CV_8U;
  img.create(static_cast<int>(h), static_cast<int>(w), CV_MAKETYPE(depth, png_get_channels(r.png, r.info)));
  rows.resize(h);
  for (png_uint_32 y = 0; y < h; ++y) rows[y] = img.ptr(static_cast<int>(y));
  png_read_image(r.png, rows.data());
  png_read_end(r.png, nullptr);
  return img;
}

/// libjpeg's error manager: errors and warnings (corrupt data, a premature end) both end the decode with the
/// library's message, which would otherwise go to stderr; trace messages are dropped.
struct JpegErrorManager {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = {};
};
void jpeg_fail(j_common_ptr c) {
  auto* e = reinterpret_cast<JpegErrorManager*>(c->err);
  (*c->err->format_message)(c, e->message);
  std::longjmp(e->jump, 1);
}
void jpeg_message(j_common_ptr c, int level) {
  if (level < 0) jpeg_fail(c);  // a warning: corrupt data, which libjpeg would patch over with grey
}

struct JpegReader {
  jpeg_decompress_struct info{};
  JpegErrorManager error;
  bool created = false;
  ~JpegReader() {
    if (created) jpeg_destroy_decompress(&info);
  }
};

/// A JPEG decoded as cv::imread(path, flags) decodes it (the same libjpeg, BGR order, grey expanded or kept as the
/// flags say), except that EXIF orientation is not applied. std::nullopt for CMYK/YCCK files, which OpenCV converts
/// itself. Throws clothsense::Error with libjpeg's message on a corrupt or truncated file.
std::optional<cv::Mat> decode_jpeg(const std::string& path, int flags) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "cannot open");
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  JpegReader r;
  r.info.err = jpeg_std_error(&r.error.mgr);
  r.error.mgr.error_exit = jpeg_fail;
  r.error.mgr.emit_message = jpeg_message;
  cv::Mat img;
  if (setjmp(r.error.jump)) throw Error(path, std::string("corrupt or truncated JPEG (") + r.error.message + ")");
  jpeg_create_decompress(&r.info);
  r.created = true;
  jpeg_mem_src(&r.info, bytes.data(), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&r.info, TRUE);
  check_limits({static_cast<int>(r.info.image_width), static_cast<int>(r.info.image_height)}, path);
  if (r.info.jpeg_color_space == JCS_CMYK || r.info.jpeg_color_space == JCS_YCCK) return std::nullopt;
  const bool keep = flags == cv::IMREAD_UNCHANGED || (flags & cv::IMREAD_ANYCOLOR);
  const bool gray = flags == cv::IMREAD_GRAYSCALE || (keep && r.info.num_components == 1);
  r.info.out_color_space = gray ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_start_decompress(&r.info);
  img.create(static_cast<int>(r.info.output_height), static_cast<int>(r.info.output_width), gray ? CV_8UC1 : CV_8UC3);
  while (r.info.output_scanline < r.info.output_height) {
    JSAMPROW row = img.ptr(static_cast<int>(r.info.output_scanline));
    jpeg_read_scanlines(&r.info, &row, 1);
  }
  jpeg_finish_decompress(&r.info);
  return img;
}

/// What the first bytes of an image file say: its format, and its size when the header holds it ((-1, -1) for
/// other formats and for a PNG too short to hold its header). One read serves the limit check and the decoder's
/// choice.
struct ImageHeader {
  enum class Kind { kPng, kJpeg, kOther } kind = Kind::kOther;
  cv::Size size{-1, -1};
};

ImageHeader read_image_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "cannot open");
  unsigned char head[24] = {};
  in.read(reinterpret_cast<char*>(head), sizeof head);
  const std::streamsize n = in.gcount();
  ImageHeader h;
  if (n >= 8 && std::equal(kPngSignature, kPngSignature + 8, head)) {
    h.kind = ImageHeader::Kind::kPng;
    if (n >= 24) h.size = {static_cast<int>(big_endian_u32(head + 16)), static_cast<int>(big_endian_u32(head + 20))};
  } else if (n >= 3 && head[0] == 0xFF && head[1] == 0xD8 && head[2] == 0xFF) {
    h.kind = ImageHeader::Kind::kJpeg;
    in.clear();
    h.size = jpeg_size(in);
  }
  return h;
}

}  // namespace

cv::Size image_file_size(const std::string& path) { return read_image_header(path).size; }

cv::Mat read_image_file(const std::string& path, int flags) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path, "is a folder, not an image file");
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(path, "no such file");
  // The size from the raw header (before any decoder, whose checks a broken header could stop first).
  const ImageHeader header = read_image_header(path);
  check_limits(header.size, path);
  // Every PNG and JPEG, also one too short to hold its header (size unknown): OpenCV's libpng and libjpeg would
  // print to stderr.
  if (header.kind == ImageHeader::Kind::kPng) return decode_png(path, flags);
  if (header.kind == ImageHeader::Kind::kJpeg)
    if (std::optional<cv::Mat> jpeg = decode_jpeg(path, flags)) return *jpeg;
  cv::Mat img = cv::imread(path, flags);
  if (img.empty()) throw Error(path, "cannot decode image (truncated or not an image)");
  check_limits(img.size(), path);
  return img;
}

void check_sensor_image_size(const cv::Mat& image, const std::string& path) {
  if (image.cols < kMinSensorImageSidePx || image.rows < kMinSensorImageSidePx)
    throw Error(path, "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                          " px, smaller than the " + std::to_string(kMinSensorImageSidePx) + " px a side a sensor "
                          "image must have");
}

}  // namespace clothsense::core

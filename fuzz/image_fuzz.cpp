// Image files: core::read_image_file with each of its flags, image_file_size, the depth and colour readers of
// frames (core::read_depth_png, core::read_color_image) and the height PNG of unfolding
// (unfolding::read_height_png). The first byte picks the reader; the rest is the file.
#include <opencv2/imgcodecs.hpp>

#include "clothsense/core/frame_io.hpp"
#include "clothsense/core/image_file.hpp"
#include "clothsense/unfolding/height_image.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace core = clothsense::core;
  if (size < 1) return 0;
  const int reader = data[0] % 8;
  const std::string path = clothsense::fuzz::input_file(data + 1, size - 1, "image");
  clothsense::fuzz::expect_value_or_error([&] {
    switch (reader) {
      case 0:
        (void)core::read_image_file(path, cv::IMREAD_UNCHANGED);
        break;
      case 1:
        (void)core::read_image_file(path, cv::IMREAD_COLOR);
        break;
      case 2:
        (void)core::read_image_file(path, cv::IMREAD_GRAYSCALE);
        break;
      case 3:
        (void)core::read_image_file(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
        break;
      case 4:
        (void)core::read_depth_png(path, 1000.0);
        break;
      case 5:
        (void)core::read_color_image(path);
        break;
      case 6:
        (void)clothsense::unfolding::read_height_png(path);
        break;
      default:
        (void)core::image_file_size(path);
        break;
    }
  });
  return 0;
}

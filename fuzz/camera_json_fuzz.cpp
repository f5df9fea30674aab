// camera.json (core::read_camera_json): our fields and Open3D's intrinsic_matrix.
#include "clothsense/core/frame_io.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = clothsense::fuzz::input_file(data, size, "camera.json");
  clothsense::fuzz::expect_value_or_error([&] { (void)clothsense::core::read_camera_json(path); });
  return 0;
}

// Stereo calibration JSON (stereo::read_stereo_calibration), including its pose (core::pose_from_json).
#include "clothsense/stereo/stereo_calibration.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = clothsense::fuzz::input_file(data, size, "stereo.json");
  clothsense::fuzz::expect_value_or_error([&] { (void)clothsense::stereo::read_stereo_calibration(path); });
  return 0;
}

// PLY meshes (core::read_ply): ASCII and binary little-endian headers and bodies.
#include "clothsense/core/ply.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = clothsense::fuzz::input_file(data, size, "mesh.ply");
  clothsense::fuzz::expect_value_or_error([&] { (void)clothsense::core::read_ply(path); });
  return 0;
}

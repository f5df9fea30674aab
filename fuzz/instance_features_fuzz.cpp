// The lying dataset's feature cache (features::load_instance_features: cache_dir/<item>.features.bin, read by
// `clothsense classify lying --cache`).
#include "clothsense/features/low_level.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = clothsense::fuzz::input_file(data, size, "item.features.bin");
  clothsense::fuzz::expect_value_or_error([&] { (void)clothsense::features::load_instance_features(path); });
  return 0;
}

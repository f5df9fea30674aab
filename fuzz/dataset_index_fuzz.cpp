// Dataset index.json (core::read_dataset_index). The folder holds one image file, so items that list
// "files": {"color": "a.png"} pass the existence check and the rest of the item is read.
#include "clothsense/core/dataset_index.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fz = clothsense::fuzz;
  static const std::filesystem::path dir = [] {
    const auto d = fz::scratch_dir() / "dataset";
    std::filesystem::create_directories(d);
    std::ofstream(d / "a.png") << "x";
    return d;
  }();
  fz::write_bytes(dir / "index.json", data, size);
  fz::expect_value_or_error([&] { (void)clothsense::core::read_dataset_index(dir.string()); });
  return 0;
}

// Frame folders (core::FrameSequence and its frames): the input is a whole folder, files one after another, each
// introduced by a line "@@ <name>" (name: letters, digits, '.', '_', '-', at most one '/'), e.g.
//   @@ camera.json\n{...}\n@@ 000000.depth.png\n<PNG bytes>\n@@ 000000.color.png\n<PNG bytes>
// so layout detection (ours, TUM associations or lists, .match files), camera.json and the images are all reached.
#include <string_view>
#include <vector>

#include "clothsense/core/frame_io.hpp"
#include "fuzz_input.hpp"

namespace {

bool valid_name(std::string_view name) {
  if (name.empty() || name.size() > 64 || name.front() == '/' || name.back() == '/') return false;
  int slashes = 0;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '_' || c == '-' || c == '/';
    if (!ok) return false;
    slashes += c == '/';
  }
  return slashes <= 1 && name.find("..") == std::string_view::npos;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  namespace fz = clothsense::fuzz;
  const fs::path dir = fz::scratch_dir() / "frames";
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);

  const std::string_view in(reinterpret_cast<const char*>(data), size);
  constexpr std::string_view kMark = "@@ ";
  std::size_t pos = in.substr(0, kMark.size()) == kMark ? 0 : in.find("\n@@ ");
  int files = 0;
  while (pos != std::string_view::npos && files < 16) {
    const std::size_t name_begin = pos + (in[pos] == '\n' ? 1 : 0) + kMark.size();
    const std::size_t name_end = in.find('\n', name_begin);
    if (name_end == std::string_view::npos) break;
    const std::string_view name = in.substr(name_begin, name_end - name_begin);
    const std::size_t next = in.find("\n@@ ", name_end);
    const std::string_view body =
        in.substr(name_end + 1, next == std::string_view::npos ? std::string_view::npos : next - name_end - 1);
    if (valid_name(name)) {
      const fs::path p = dir / std::string(name);
      fs::create_directories(p.parent_path(), ec);
      if (!ec && !fs::is_directory(p, ec))
        fz::write_bytes(p, reinterpret_cast<const std::uint8_t*>(body.data()), body.size());
      ++files;
    }
    pos = next;
  }

  fz::expect_value_or_error([&] {
    const clothsense::core::FrameSequence seq(dir.string());
    for (std::size_t i = 0; i < seq.size() && i < 4; ++i) (void)seq.read(i);
  });
  return 0;
}

// The library without the CLI: find the top item of a pile in one RGB-D frame and where to grasp it
// [Diss §3.2]. Build: see examples/CMakeLists.txt; run: grasp_top_item FRAMES_DIR [INDEX]
#include <clothsense/core/frame_io.hpp>
#include <clothsense/isolation/pile_analysis.hpp>
#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv) try {
  if (argc < 2) return std::fprintf(stderr, "usage: grasp_top_item FRAMES_DIR [INDEX]\n"), 2;
  clothsense::core::FrameSequence frames(argv[1]);  // our layout, TUM RGB-D or a .match folder
  const clothsense::core::RgbdFrame frame = frames.read(argc > 2 ? std::stoul(argv[2]) : 0);
  const auto pile = clothsense::isolation::analyze_rgbd_pile(frame, std::nullopt);  // camera pose unknown
  if (!pile.grasp) return std::printf("no top item found\n"), 0;
  std::printf("grasp at pixel (%d, %d), %.3f m from the camera\n", pile.grasp->pixel.x, pile.grasp->pixel.y,
              pile.grasp->depth_m);
} catch (const std::exception& e) {
  std::fprintf(stderr, "grasp_top_item: %s\n", e.what());
  return 1;
}

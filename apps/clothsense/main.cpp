// clothsense: perception of clothing with RGB-D and stereo sensors (see README.md).
// Exit codes (DESIGN.md): 0 ok, 1 runtime error (bad input, failed work), 2 usage error.

#include <cstdio>
#include <exception>
#include <opencv2/core/utils/logger.hpp>

#include "clothsense/core/allocator.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/staged_folder.hpp"
#include "clothsense/version.hpp"
#include "command.hpp"
#include "terminal.hpp"

int main(int argc, char** argv) try {
  clothsense::core::keep_large_blocks_in_heap();  // image-sized buffers are reused, not page-faulted in again
  CLI::App app{
      "clothsense: a laundry robot's perception of clothing with RGB-D and stereo sensors.\n"
      "Isolates the top item of a pile, classifies clothing hanging and lying, plans unfolding pulls,\n"
      "tracks a deforming garment, and simulates the world all of it runs in.\n"
      "Run 'clothsense <command> --help' for each command."};
  app.name("clothsense");
  app.set_version_flag("--version", std::string("clothsense ") + clothsense::kVersion);
  app.require_subcommand(1);
  app.fallthrough(false);
  auto commands = clothsense::app::register_commands(app);
  // Errors are ours to report, in one line: OpenCV's own warnings stay off stderr.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  // An interrupted command leaves no half-written output folder (core/staged_folder.hpp).
  clothsense::core::remove_staged_folders_on_signal();

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version: exit 0
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "clothsense: usage error: %s (see 'clothsense --help')\n", e.what());
    return 2;
  }

  for (const auto& command : commands) {
    if (!command.app->parsed()) continue;
    try {
      return command.run();
    } catch (const clothsense::Error& e) {
      clothsense::app::end_progress();
      std::fprintf(stderr, "clothsense %s: error: %s\n", command.app->get_name().c_str(), e.what());
      return 1;
    } catch (const std::exception& e) {
      clothsense::app::end_progress();
      std::fprintf(stderr, "clothsense %s: internal error: %s\n", command.app->get_name().c_str(), e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "clothsense: usage error: no command given (see 'clothsense --help')\n");
  return 2;
} catch (const std::exception& e) {
  std::fprintf(stderr, "clothsense: internal error: %s\n", e.what());
  return 1;
}

#include "terminal.hpp"

#include <unistd.h>

#include <cstdio>
#include <mutex>

namespace clothsense::app {

namespace {
std::mutex g_mutex;
bool g_line_open = false;
}  // namespace

core::ProgressFn progress_bar(bool quiet) {
  if (quiet || !::isatty(STDERR_FILENO)) return {};
  return [](const core::Progress& p) {
    std::lock_guard<std::mutex> lock(g_mutex);
    constexpr int kWidth = 30;
    if (p.total > 0) {
      const int filled = static_cast<int>(kWidth * p.done / p.total);
      std::fprintf(stderr, "\r\033[K%s [%.*s%*s] %zu/%zu", p.stage.c_str(), filled,
                   "##############################", kWidth - filled, "", p.done, p.total);
    } else {
      std::fprintf(stderr, "\r\033[K%s ... %zu", p.stage.c_str(), p.done);
    }
    g_line_open = true;
    if (p.total > 0 && p.done >= p.total) {
      std::fputc('\n', stderr);
      g_line_open = false;
    }
    std::fflush(stderr);
  };
}

void end_progress() {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_line_open) std::fputc('\n', stderr);
  g_line_open = false;
}

}  // namespace clothsense::app

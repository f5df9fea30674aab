#pragma once
// Where tests find the shared real sensor data and write their temporary files.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "clothsense/core/atomic_file.hpp"

namespace clothsense::test {

/// ../shared/data beside the repository (or $CLOTHSENSE_DATA_DIR).
inline std::filesystem::path shared_data_dir() {
  if (const char* env = std::getenv("CLOTHSENSE_DATA_DIR")) return env;
  return CLOTHSENSE_SHARED_DATA_DIR;
}

/// A fresh, empty folder for one test, under the build tree.
inline std::filesystem::path fresh_temp_dir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::filesystem::path p = std::filesystem::path(CLOTHSENSE_TEST_TMP_DIR) /
                            (std::string(info ? info->test_suite_name() : "t") + "." +
                             (info ? info->name() : "t") + "." + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

/// Every file under `dir` (path relative to it -> bytes): for tests that compare what two runs wrote.
inline std::map<std::string, std::string> tree_bytes(const std::filesystem::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file())
      files[std::filesystem::relative(e.path(), dir).string()] = core::read_text_file(e.path().string());
  return files;
}

/// Skips the test when the shared data folder is absent (a clone without ../shared).
#define CLOTHSENSE_REQUIRE_SHARED_DATA()                                                    \
  do {                                                                                      \
    if (!std::filesystem::is_directory(::clothsense::test::shared_data_dir()))              \
      GTEST_SKIP() << "shared data not found at " << ::clothsense::test::shared_data_dir(); \
  } while (0)

}  // namespace clothsense::test

#include "clothsense/core/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "clothsense/core/error.hpp"
#include "support/test_paths.hpp"

namespace clothsense::core {
namespace {

TEST(AtomicFile, FailedWriteLeavesNoFileAndKeepsTheOldOne) {
  const auto dir = test::fresh_temp_dir("atomic");
  const std::string p = (dir / "report.json").string();
  write_text_file(p, "old");
  EXPECT_THROW(write_atomically(p,
                                [](const std::string& tmp) {
                                  std::ofstream(tmp) << "half";
                                  throw Error("writer", "interrupted");
                                }),
               Error);
  EXPECT_EQ(read_text_file(p), "old");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 1);
}

TEST(AtomicFile, TemporaryNameKeepsTheExtension) {
  const auto dir = test::fresh_temp_dir("ext");
  std::string seen;
  write_atomically((dir / "a.png").string(), [&](const std::string& tmp) {
    seen = tmp;
    std::ofstream(tmp) << "x";
  });
  EXPECT_EQ(std::filesystem::path(seen).extension(), ".png");
  EXPECT_TRUE(std::filesystem::exists(dir / "a.png"));
}

TEST(AtomicFile, AFolderIsNamedAsAFolderWhenWrittenOrRead) {
  // Writing a model "into" a folder said "cannot write: Success" (the message read after a second call reset the
  // error code); reading one said "basic_filebuf::underflow".
  const auto dir = test::fresh_temp_dir("folder");
  try {
    write_text_file(dir.string(), "x");
    FAIL() << "a folder was written as a file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is a folder"), std::string::npos) << e.what();
  }
  try {
    (void)read_text_file(dir.string());
    FAIL() << "a folder was read as a file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is a folder, not a file"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(std::filesystem::is_directory(dir));
}

TEST(AtomicFile, AnUnwritablePlaceIsOneErrorWithItsReasonAndNothingOnStderr) {
  // cv::imwrite printed "[ WARN ...] imwrite_(...): can't open file for writing" before our error. Tests run as root,
  // so a permission cannot stop a write; sysfs refuses new files to anyone.
  if (!std::filesystem::is_directory("/sys/kernel")) GTEST_SKIP() << "no sysfs here";
  testing::internal::CaptureStderr();
  try {
    write_image("/sys/kernel/clothsense-test.png", cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
    ADD_FAILURE() << "wrote into sysfs";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open for writing: "), std::string::npos) << e.what();
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_THROW(write_image((test::fresh_temp_dir("ext") / "x.bogus").string(), cv::Mat(4, 4, CV_8U)), Error);
}

TEST(AtomicFile, MissingFolderIsAnError) {
  EXPECT_THROW(write_text_file("/nonexistent-clothsense-dir/x.txt", "x"), Error);
  EXPECT_THROW(write_image("/tmp/x.png", cv::Mat()), Error);
}

}  // namespace
}  // namespace clothsense::core

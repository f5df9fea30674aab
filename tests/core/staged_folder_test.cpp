#include "clothsense/core/staged_folder.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <stdexcept>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "support/test_paths.hpp"

namespace fs = std::filesystem;

namespace clothsense {
namespace {

// Every entry of `dir` whose name marks a temporary folder of ours.
int temporaries_in(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) ++n;
  return n;
}

TEST(StagedFolder, FilesAppearInANewNestedTargetOnlyAtCommit) {
  const fs::path tmp = test::fresh_temp_dir("t");
  const fs::path target = tmp / "a" / "b" / "out";
  core::StagedFolder out(target.string());
  core::write_text_file(out.file("one.txt"), "1\n");
  fs::create_directories(fs::path(out.path()) / "sub");
  core::write_text_file(out.file("sub/two.txt"), "2\n");
  EXPECT_FALSE(fs::exists(tmp / "a")) << "nothing under the target's name before commit";
  EXPECT_EQ(temporaries_in(tmp), 1);
  out.commit();
  EXPECT_EQ(core::read_text_file((target / "one.txt").string()), "1\n");
  EXPECT_EQ(core::read_text_file((target / "sub" / "two.txt").string()), "2\n");
  EXPECT_EQ(out.final_file("one.txt"), (target / "one.txt").string());
  EXPECT_EQ(temporaries_in(tmp), 0);
}

TEST(StagedFolder, AnExceptionBeforeCommitLeavesNothing) {
  const fs::path tmp = test::fresh_temp_dir("t");
  const fs::path target = tmp / "out";
  try {
    core::StagedFolder out(target.string());
    core::write_text_file(out.file("frame.txt"), "half of the work\n");
    throw std::runtime_error("a bad frame");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(fs::exists(target));
  EXPECT_EQ(temporaries_in(tmp), 0);
}

TEST(StagedFolder, AnExistingTargetKeepsOtherEntriesAndGetsTheNewOnes) {
  const fs::path target = test::fresh_temp_dir("out");
  core::write_text_file((target / "keep.txt").string(), "mine\n");
  core::write_text_file((target / "same.txt").string(), "old\n");
  fs::create_directories(target / "dir");
  core::write_text_file((target / "dir" / "stale.txt").string(), "old\n");
  core::StagedFolder out(target.string() + "/");
  core::write_text_file(out.file("same.txt"), "new\n");
  fs::create_directories(fs::path(out.path()) / "dir");
  core::write_text_file(out.file("dir/fresh.txt"), "new\n");
  core::write_text_file(out.file("added.txt"), "new\n");
  EXPECT_EQ(core::read_text_file((target / "same.txt").string()), "old\n");
  out.commit();
  EXPECT_EQ(core::read_text_file((target / "keep.txt").string()), "mine\n");
  EXPECT_EQ(core::read_text_file((target / "same.txt").string()), "new\n");
  EXPECT_EQ(core::read_text_file((target / "added.txt").string()), "new\n");
  EXPECT_TRUE(fs::exists(target / "dir" / "fresh.txt"));
  EXPECT_FALSE(fs::exists(target / "dir" / "stale.txt")) << "a folder of the same name is replaced whole";
  EXPECT_EQ(temporaries_in(target.parent_path()), 0);
}

TEST(StagedFolder, ATargetThatIsAFileIsRefusedBeforeAnyWork) {
  const fs::path tmp = test::fresh_temp_dir("t");
  core::write_text_file((tmp / "file").string(), "x\n");
  try {
    core::StagedFolder out((tmp / "file").string());
    FAIL() << "a file accepted as output folder";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a folder"), std::string::npos) << e.what();
  }
  EXPECT_THROW(core::StagedFolder(""), Error);
  EXPECT_THROW(core::StagedFolder((tmp / "file" / "below" / "out").string()), Error) << "a path below a file";
  EXPECT_EQ(temporaries_in(tmp), 0);
}

TEST(StagedFolder, CommittingTwiceIsAnError) {
  const fs::path tmp = test::fresh_temp_dir("t");
  core::StagedFolder out((tmp / "out").string());
  out.commit();
  EXPECT_THROW(out.commit(), Error);
}

// The handler removes the temporary folder (files and a sub-folder in it) and ends the process by the signal.
void write_then_raise(const fs::path& target, int sig) {
  core::remove_staged_folders_on_signal();
  core::StagedFolder out(target.string());
  fs::create_directories(fs::path(out.path()) / "sub");
  for (int i = 0; i < 300; ++i)  // more entries than one read of the folder returns
    core::write_text_file(out.file("sub/file_with_a_long_name_" + std::to_string(i) + ".txt"), "x\n");
  core::write_text_file(out.file("top.txt"), "x\n");
  std::raise(sig);
}

TEST(StagedFolderDeathTest, AnInterruptLeavesNoTemporaryFolder) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  for (int sig : {SIGINT, SIGTERM}) {
    const fs::path tmp = test::fresh_temp_dir("t" + std::to_string(sig));
    const fs::path target = tmp / "out";
    EXPECT_EXIT(write_then_raise(target, sig), testing::KilledBySignal(sig), "");
    EXPECT_FALSE(fs::exists(target));
    EXPECT_EQ(temporaries_in(tmp), 0) << "signal " << sig;
  }
}

}  // namespace
}  // namespace clothsense

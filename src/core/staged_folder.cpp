#include "clothsense/core/staged_folder.hpp"

#include <fcntl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>
#include <filesystem>

#include "clothsense/core/error.hpp"

namespace fs = std::filesystem;

namespace clothsense::core {

namespace {

// The live temporary folders, for the signal handler: fixed storage, so that the handler reads it without
// allocating. state: 0 free, 1 being filled, 2 live.
constexpr int kSlots = 32;
constexpr std::size_t kPathMax = 4096;
struct Slot {
  std::atomic<int> state{0};
  char path[kPathMax];
};
Slot g_slots[kSlots];
std::atomic<int> g_counter{0};

int register_slot(const std::string& path) {
  if (path.size() >= kPathMax) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!g_slots[i].state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
    g_slots[i].state.store(2);
    return i;
  }
  return -1;  // more live folders than slots: an interrupt then leaves this one behind
}

void release_slot(int i) {
  if (i >= 0) g_slots[i].state.store(0);
}

// Removes the entry `name` of the folder `parent_fd` and, if it is a folder, everything in it. Async-signal-safe:
// raw system calls and stack buffers only (no opendir, whose buffer is allocated).
struct LinuxDirent64 {
  std::uint64_t d_ino;
  std::int64_t d_off;
  unsigned short d_reclen;
  unsigned char d_type;
  char d_name[1];
};

void remove_tree_at(int parent_fd, const char* name, int depth) {
  if (unlinkat(parent_fd, name, 0) == 0 || depth > 16) return;  // a file, or too deep to follow
  const int fd = openat(parent_fd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return;
  alignas(8) char buf[4096];
  for (int pass = 0; pass < 64; ++pass) {  // removing while reading may skip entries: read again until empty
    bool any = false;
    lseek(fd, 0, SEEK_SET);
    for (;;) {
      const long n = syscall(SYS_getdents64, fd, buf, sizeof buf);
      if (n <= 0) break;
      for (long off = 0; off < n;) {
        const auto* d = reinterpret_cast<const LinuxDirent64*>(buf + off);
        off += d->d_reclen;
        if (std::strcmp(d->d_name, ".") == 0 || std::strcmp(d->d_name, "..") == 0) continue;
        any = true;
        remove_tree_at(fd, d->d_name, depth + 1);
      }
    }
    if (!any) break;
  }
  close(fd);
  unlinkat(parent_fd, name, AT_REMOVEDIR);
}

extern "C" void remove_staged_and_reraise(int sig) {
  for (auto& slot : g_slots)
    if (slot.state.load() == 2) remove_tree_at(AT_FDCWD, slot.path, 0);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

StagedFolder::StagedFolder(const std::string& target) : target_(target) {
  if (target.empty()) throw Error("output folder", "no folder given");
  std::error_code ec;
  if (fs::exists(target, ec) && !fs::is_directory(target, ec)) throw Error(target, "exists and is not a folder");
  fs::path full = fs::absolute(target, ec).lexically_normal();
  if (full.filename().empty()) full = full.parent_path();  // "out/" → "out"
  full_target_ = full.string();
  if (full == full.root_path()) throw Error(target, "cannot write into the file system's root as an output folder");
  // The temporary folder lives in the nearest existing ancestor, on the same file system as the target, so that
  // commit() is a rename.
  fs::path home = full.parent_path();
  std::string first_missing = full.filename().string();
  while (!fs::is_directory(home, ec)) {
    if (fs::exists(home, ec)) throw Error(target, "cannot create the folder: " + home.string() + " is not a folder");
    first_missing = home.filename().string();
    home = home.parent_path();
    if (home == home.root_path() && !fs::is_directory(home, ec)) throw Error(target, "no existing parent folder");
  }
  const fs::path staging = home / ("." + first_missing + ".tmp-" + std::to_string(::getpid()) + "-" +
                                   std::to_string(g_counter.fetch_add(1)));
  staging_ = staging.string();
  slot_ = register_slot(staging_);
  fs::create_directory(staging, ec);
  if (ec) {
    release_slot(slot_);
    throw Error(target, "cannot write here: " + ec.message() + " (creating " + staging_ + ")");
  }
}

StagedFolder::~StagedFolder() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
  release_slot(slot_);
}

std::string StagedFolder::file(const std::string& name) const { return (fs::path(staging_) / name).string(); }

std::string StagedFolder::final_file(const std::string& name) const { return (fs::path(target_) / name).string(); }

void StagedFolder::commit() {
  if (committed_) throw Error(target_, "output folder committed twice");
  try {
    std::error_code ec;
    if (!fs::exists(target_)) {
      const fs::path full(full_target_);
      fs::create_directories(full.parent_path(), ec);
      if (ec) throw Error(target_, "cannot create the folder's parent: " + ec.message());
      fs::rename(staging_, full, ec);
      if (!ec) {
        committed_ = true;
        return;
      }
      throw Error(target_, "cannot move the finished output into place: " + ec.message());
    }
    if (!fs::is_directory(target_)) throw Error(target_, "exists and is not a folder");
    // An existing folder: entry by entry, replacing those of the same name and keeping the others.
    for (const auto& entry : fs::directory_iterator(staging_)) {
      const fs::path to = fs::path(target_) / entry.path().filename();
      if (fs::is_directory(fs::symlink_status(to))) fs::remove_all(to);
      fs::rename(entry.path(), to, ec);
      if (ec) throw Error(to.string(), "cannot move the finished output into place: " + ec.message());
    }
    fs::remove(staging_, ec);
    committed_ = true;
  } catch (const fs::filesystem_error& e) {
    throw Error(target_, std::string("cannot move the finished output into place: ") + e.code().message());
  }
}

void remove_staged_folders_on_signal() {
  struct sigaction sa {};
  sa.sa_handler = remove_staged_and_reraise;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
}

}  // namespace clothsense::core

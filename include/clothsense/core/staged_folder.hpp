#pragma once
/// \file staged_folder.hpp
/// All-or-nothing output folders: a command that writes many files (a tracked sequence, a simulated scene, the
/// demo's page) writes them into a hidden temporary folder beside the target and moves them into place only when
/// it has finished, so a run that fails or is interrupted leaves nothing under the target's name (DESIGN.md,
/// "On-disk formats"; issue 22).

#include <string>

namespace clothsense::core {

/// One output folder written all-or-nothing.
///
///     StagedFolder out(args.out);              // checks `args.out`, creates ".NAME.tmp-PID" beside it
///     write_ply(out.file("000000.mesh.ply"), mesh);
///     out.commit();                            // the files appear in args.out
///
/// The target may exist (a folder: entries of the same name are replaced, others kept) or not (it is created
/// with its parents at commit()). The destructor removes the temporary folder unless commit() ran, so an
/// exception leaves nothing. remove_staged_folders_on_signal() extends that to SIGINT, SIGTERM and SIGHUP.
class StagedFolder {
 public:
  /// Throws clothsense::Error if `target` exists and is not a folder, or the temporary folder cannot be
  /// created (the target's place is not writable): checked before any work is done.
  explicit StagedFolder(const std::string& target);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  /// The temporary folder: where the files are written until commit().
  const std::string& path() const { return staging_; }
  /// path()/name.
  std::string file(const std::string& name) const;
  /// The folder the files end up in, as given.
  const std::string& target() const { return target_; }
  /// target()/name: where a file written as file(name) is after commit().
  std::string final_file(const std::string& name) const;

  /// Moves every entry of the temporary folder into the target (replacing entries of the same name) and removes
  /// the temporary folder. Throws clothsense::Error naming the target if a move fails.
  void commit();

 private:
  std::string target_, full_target_, staging_;  // as given; absolute and normalised; the temporary folder
  int slot_ = -1;  // this folder's entry in the signal handler's table, or -1
  bool committed_ = false;
};

/// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove every live StagedFolder's temporary folder and
/// then end the process as the signal would have. For programs (the clothsense tool calls it in main); a library
/// never installs signal handlers on its own.
void remove_staged_folders_on_signal();

}  // namespace clothsense::core

#pragma once
// What every `nanoservo` subcommand shares: the error type for bad input, and an output
// directory that appears only when the whole job succeeded (no partial output on error).
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace nanoservo::cli {

// Bad input from the user (file, flag, value). main() prints its message once, exits 2.
class UserError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A board's port that worked has gone (unplugged, the virtual board or QEMU ended): what was
// being done is incomplete. main() prints its message once, exits 3.
class DeviceLost : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The user interrupted a job (SIGINT, SIGTERM) that then wound down cleanly: nothing written.
// main() prints its message once, exits 130 (128 + SIGINT, the shells' code for an interrupt).
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Refuses, before any work, an output directory that StagedOutputDir could not create or fill:
// the target exists as a file or as a directory it cannot write in, or its nearest existing
// ancestor is a file or not writable. Creates
// nothing, so a job that fails its input checks afterwards still leaves no trace.
void check_output_target(const std::filesystem::path& target);

// Files are written into a hidden staging directory beside the target and moved into place by
// commit(). If the job throws, the destructor removes the staging directory and the parent
// directories it had to create, so a failed run leaves the file system as it was.
class StagedOutputDir {
 public:
  explicit StagedOutputDir(std::filesystem::path target);
  StagedOutputDir(const StagedOutputDir&) = delete;
  StagedOutputDir& operator=(const StagedOutputDir&) = delete;
  ~StagedOutputDir();

  // Where to write a file that will end up as target/name.
  [[nodiscard]] std::filesystem::path path(const std::string& name) const;
  [[nodiscard]] const std::filesystem::path& staging() const { return staging_; }
  [[nodiscard]] const std::filesystem::path& target() const { return target_; }
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path staging_;
  std::vector<std::filesystem::path> created_parents_;  // deepest first
  bool committed_ = false;
};

}  // namespace nanoservo::cli

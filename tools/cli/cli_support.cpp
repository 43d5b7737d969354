#include "cli_support.hpp"

#include <unistd.h>

#include <random>
#include <system_error>

namespace nanoservo::cli {
namespace fs = std::filesystem;

void check_output_target(const fs::path& target) {
  if (target.empty()) throw UserError("--out: an output directory is required");
  if (fs::exists(target) && !fs::is_directory(target)) {
    throw UserError("--out " + target.string() + ": exists and is not a directory");
  }
  // An existing directory takes the files at commit(): one it cannot write in let the whole
  // job run, print its results, and end in "internal error: cannot rename", exit 3.
  if (fs::is_directory(target) && ::access(target.c_str(), W_OK | X_OK) != 0) {
    throw UserError("--out " + target.string() + ": cannot write in " + target.string());
  }
  fs::path ancestor = fs::absolute(target).parent_path();
  while (!fs::exists(ancestor) && ancestor.has_relative_path()) ancestor = ancestor.parent_path();
  if (!fs::is_directory(ancestor)) {
    throw UserError("--out " + target.string() + ": " + ancestor.string() + " is not a directory");
  }
  if (::access(ancestor.c_str(), W_OK | X_OK) != 0) {
    throw UserError("--out " + target.string() + ": cannot write in " + ancestor.string());
  }
}

StagedOutputDir::StagedOutputDir(fs::path target) : target_(std::move(target)) {
  check_output_target(target_);
  const fs::path parent = fs::absolute(target_).parent_path();
  // The directories made for the staging directory go again if the job fails: remember the
  // missing ones, deepest first (a failed run below new/a/b left new/a/b behind).
  for (fs::path missing = parent; !fs::exists(missing) && missing.has_relative_path();
       missing = missing.parent_path()) {
    created_parents_.push_back(missing);
  }
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw UserError("--out " + target_.string() + ": cannot create " + parent.string());
  std::random_device seed;
  staging_ = parent / (".nanoservo-staging-" + std::to_string(seed()));
  fs::create_directory(staging_, ec);
  if (ec) throw UserError("--out " + target_.string() + ": cannot write in " + parent.string());
}

StagedOutputDir::~StagedOutputDir() {
  if (!committed_) {
    std::error_code ignored;
    fs::remove_all(staging_, ignored);
    // remove(), not remove_all(): a directory that something else filled meanwhile stays.
    for (const fs::path& made : created_parents_) fs::remove(made, ignored);
  }
}

fs::path StagedOutputDir::path(const std::string& name) const {
  return staging_ / name;
}

void StagedOutputDir::commit() {
  fs::create_directories(target_);
  for (const auto& entry : fs::directory_iterator(staging_)) {
    const fs::path destination = target_ / entry.path().filename();
    std::error_code ec;
    fs::remove_all(destination, ec);
    fs::rename(entry.path(), destination);
  }
  fs::remove_all(staging_);
  committed_ = true;
}

}  // namespace nanoservo::cli

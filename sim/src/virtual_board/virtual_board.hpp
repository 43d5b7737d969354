#pragma once
// `nanoservo virtual-board`: the firmware's ServoApp on the simulated stage, paced to the wall
// clock, behind a pseudo-terminal. It boots idle with no controller, as the board does (safe
// boot: the DAC at the safe code, never arming by itself), and serves its port until SIGINT,
// SIGTERM or SIGHUP.
#include <cstdio>
#include <string>

#include "virtual_stage.hpp"

namespace nanoservo::sim {

struct VirtualBoardOptions {
  VirtualStageOptions stage;
  double speed = 1.0;     // simulated seconds per wall second
  std::string link_file;  // where to write the pty's path too (empty: nowhere)
};

// The first line it prints on `out` ("virtual board on /dev/pts/N"), for scripts.
inline constexpr const char* kAnnouncement = "virtual board on ";

// Describes the stage first (throws ScenarioError, before anything is opened), then runs until
// a stop signal; throws PtyError when no pty can be opened. Progress and the closing summary go
// to `log`.
void run_virtual_board(const VirtualBoardOptions& options, std::FILE* out, std::FILE* log);

}  // namespace nanoservo::sim

#pragma once
// A controller.bin onto a board (firmware/link/README.md, "Load sequence"): read and checked on
// the host first, so a blob the board would refuse for its loop rate or format is refused
// before a byte goes out, then load-begin, the chunks (a progress line each) and load-commit.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "nanoservo/blob/coefficient_blob.hpp"
#include "nanoservo/board/board_session.hpp"
#include "nanoservo/link/messages.hpp"

namespace nanoservo::cli {

struct ControllerFile {
  std::string path;  // the controller.bin read
  std::string name;  // what the board is told (its directory's name)
  std::vector<std::byte> bytes;
  blob::CoefficientSet coefficients;
};

// DIR (its controller.bin) or a file. Throws UserError naming the file and the blob problem.
ControllerFile read_controller(const std::string& dir_or_file);

// The blob's design rate for the board's numeric format against hello's loop rate. Throws
// UserError naming both rates, or the missing format.
void check_against(const ControllerFile& c, const link::HelloInfo& h);

// Uploads; `progress(sent, total)` after each acknowledged chunk. Throws UserError with the
// board's verdict when it refuses.
link::CommitInfo upload(board::BoardSession& session, const ControllerFile& c,
                        const link::HelloInfo& h,
                        const std::function<void(std::size_t, std::size_t)>& progress);

}  // namespace nanoservo::cli

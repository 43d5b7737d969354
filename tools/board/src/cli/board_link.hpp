#pragma once
// What the `nanoservo board` subcommands share on top of a BoardSession: the errors as the
// program's exit codes (tools/board/README.md, "Errors"), hello with its version check, a
// response's verdict, status, and stop with its wait for idle.
#include <chrono>
#include <functional>
#include <string>

#include "board_options.hpp"
#include "nanoservo/board/board_session.hpp"
#include "nanoservo/link/messages.hpp"

namespace nanoservo::cli {

// Opens the session on the options' port and runs `body` with it. A port that cannot be opened
// and a firmware of another protocol version are bad input (UserError, exit 2); a missing
// response and a lost port are DeviceLost (exit 3), `lost_suffix` appended (e.g. "; nothing
// written").
void with_board(const BoardOptions& options, const std::function<void(board::BoardSession&)>& body,
                const std::string& lost_suffix = "");

// Throws UserError "COMMAND: refused: <the board's reason>" unless the response is ok.
void expect_ok(const link::Response& r, link::CommandId command);

link::HelloInfo hello(board::BoardSession& session);
link::StatusInfo status(board::BoardSession& session);

std::string describe(const link::HelloInfo& h);
std::string describe(const link::StatusInfo& s);
std::string state_name(std::uint8_t state);

// Sends stop, then asks for status until the board is idle; throws DeviceLost when it is not
// idle within `bound` (naming the state it is in).
link::StatusInfo stop_and_wait(board::BoardSession& session, std::chrono::milliseconds bound);

}  // namespace nanoservo::cli

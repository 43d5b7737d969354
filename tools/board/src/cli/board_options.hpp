#pragma once
// What every `nanoservo board` subcommand shares: the port and its baud rate.
#include <CLI/CLI.hpp>
#include <memory>
#include <string>

namespace nanoservo::cli {

struct BoardOptions {
  std::string port;
  unsigned baud = 115200;
};

// Each `board` subcommand registers itself on the `board` app with the shared options.
void add_board_monitor(CLI::App& board, std::shared_ptr<const BoardOptions> options);

}  // namespace nanoservo::cli

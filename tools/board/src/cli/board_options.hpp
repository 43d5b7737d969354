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
void add_board_state_commands(CLI::App& board, std::shared_ptr<const BoardOptions> options);
void add_board_load(CLI::App& board, std::shared_ptr<const BoardOptions> options);
void add_board_track(CLI::App& board, std::shared_ptr<const BoardOptions> options);
void add_board_run(CLI::App& board, std::shared_ptr<const BoardOptions> options);

}  // namespace nanoservo::cli

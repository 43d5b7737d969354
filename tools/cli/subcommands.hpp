#pragma once
// Each subcommand provides one registration function. It adds its CLI11 subcommand with its
// options and a callback; the callback throws UserError for bad input.
#include <CLI/CLI.hpp>

namespace nanoservo::cli {
void add_design_command(CLI::App& app);
void add_sim_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_virtual_board_command(CLI::App& app);
void add_board_command(CLI::App& app);
void add_identify_command(CLI::App& app);
}  // namespace nanoservo::cli

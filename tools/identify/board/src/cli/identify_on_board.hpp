#pragma once
// `nanoservo identify --port PATH`: the options of the measurement on a board and the run that
// hands its frf.csv rows to the fit (identify_command.cpp). Progress line per point; the
// board time of the plan; Ctrl-C stops the board (exit 130), a fault during the run names the
// point it reached (exit 3); either way nothing is written.
#include <CLI/CLI.hpp>
#include <string>

#include "nanoservo/identify/board/board_identification.hpp"

namespace nanoservo::cli {

struct BoardIdentifyOptions {
  std::string port;
  unsigned baud = 115200;
  identify::Excitation excitation;
};

// Adds --port, --baud and the excitation's options to the identify subcommand.
void add_board_identify_options(CLI::App& identify, BoardIdentifyOptions& o);

// Runs the measurement; UserError for a refused plan or bad options (exit 2), DeviceLost for
// a lost board or a run that ended early (exit 3), Interrupted for Ctrl-C (exit 130).
identify::FrfData identify_on_board(const BoardIdentifyOptions& o,
                                    const identify::PlantGuess& plant);

}  // namespace nanoservo::cli

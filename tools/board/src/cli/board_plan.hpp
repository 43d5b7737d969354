#pragma once
// A scenario of `nanoservo sim` as the commands that set a board up the same way: the closed
// loop's description is built exactly as sim builds it (describe_loop), and its firmware
// configuration (closed_loop::servo_config: reference, antiwindup mode, supervisor limits in
// the scenario's encoder counts, test-signal injection) goes out as one configure request. What
// the board keeps (encoder and DAC scales, the loop rate, the safe code) is the board's.
#include <cstdint>
#include <string>
#include <vector>

#include "controller_source.hpp"
#include "nanoservo/board/board_session.hpp"
#include "nanoservo/link/messages.hpp"
#include "run.hpp"
#include "scenario.hpp"
#include "scenario_loop.hpp"

namespace nanoservo::cli {

struct BoardPlan {
  sim::Scenario scenario;
  sim::RunRequest request;
  sim::ControllerSet controllers;
  sim::ScenarioLoop loop;
  // What of the scenario lives in the plant, not in the firmware: a board cannot be told it
  // (a virtual board takes it from its own --scenario).
  std::vector<std::string> plant_only;
};

// Throws UserError for a scenario sim would refuse, or one at another loop rate than hello's.
// `controller_dir` empty: the scenario's built-in controller describes the loop.
BoardPlan plan_for(const sim::Scenario& scenario, const std::string& aw,
                   const std::string& controller_dir, const link::HelloInfo& hello);

link::ConfigureRequest configure_request(const BoardPlan& plan, std::uint32_t watchdog_ms);

// Sends the plan's configure; throws UserError with the board's verdict.
void configure(board::BoardSession& session, const BoardPlan& plan, std::uint32_t watchdog_ms);

}  // namespace nanoservo::cli

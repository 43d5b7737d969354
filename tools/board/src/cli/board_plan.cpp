#include "board_plan.hpp"

#include "board_link.hpp"
#include "cli_support.hpp"
#include "nanoservo/closed_loop/loop_setup.hpp"
#include "nanoservo/config/toml_table_reader.hpp"
#include "nanoservo/link/config_mapping.hpp"

namespace nanoservo::cli {

BoardPlan plan_for(const sim::Scenario& scenario, const std::string& aw,
                   const std::string& controller_dir, const link::HelloInfo& hello) {
  BoardPlan p;
  p.scenario = scenario;
  if (!same_sample_rate(hello.loop_rate_hz, static_cast<float>(scenario.sample_rate_hz))) {
    throw UserError("scenario " + scenario.name + " runs at " +
                    config::format_number(scenario.sample_rate_hz) + " Hz, the board's loop at " +
                    config::format_number(static_cast<double>(hello.loop_rate_hz)) + " Hz");
  }
  p.request.aw = aw;
  p.request.numeric = hello.numeric == 1 ? "q31" : "f32";
  p.request.keep_trace = false;
  try {
    p.controllers = controller_dir.empty() ? sim::builtin_controller(scenario.controller)
                                           : sim::load_controller_dir(controller_dir);
    p.loop = sim::describe_loop(scenario, sim::scenario_cases(scenario).front(), p.request,
                                p.controllers);
  } catch (const sim::ScenarioError& e) {
    throw UserError(e.what());
  }
  if (scenario.output_disturbance.enabled) p.plant_only.push_back("[output_disturbance]");
  if (scenario.sensor.jump_at_s || scenario.sensor.lost_from_s) {
    p.plant_only.push_back("[sensor] faults");
  }
  if (scenario.cases.size() > 1) p.plant_only.push_back("[[cases]] beyond the first");
  return p;
}

link::ConfigureRequest configure_request(const BoardPlan& plan, std::uint32_t watchdog_ms) {
  return link::request_from(closed_loop::servo_config(plan.loop.input), watchdog_ms);
}

void configure(board::BoardSession& session, const BoardPlan& plan, std::uint32_t watchdog_ms) {
  expect_ok(session.request(link::CommandId::kConfigure, configure_request(plan, watchdog_ms)),
            link::CommandId::kConfigure);
}

}  // namespace nanoservo::cli

// One closed loop: `nanoservo sim` (run_case) and the processor-in-the-loop path (the same
// description encoded and decoded by the wire format, then run as the MPS2 image runs it,
// closed_loop::run_decoded) give the same indices, bit for bit. The target.pil.* tests prove the
// PIL path equal to the QEMU images; with this test the images prove the loop that writes
// metrics.json. The cases cover what the PIL path once left out: the supervisor's limits scaled
// to another encoder (fig12-50hz's 1 pm count: with the 1.2 nm defaults its travel limit would
// be 0.12 um), the encoder's injected faults, and the scenario's interference.
#include <gtest/gtest.h>

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "nanoservo/closed_loop/pil_run.hpp"
#include "nanoservo/closed_loop/wire_format.hpp"
#include "run.hpp"
#include "scenario.hpp"
#include "scenario_loop.hpp"

namespace nanoservo::sim {
namespace {

struct PilPath {
  Metrics metrics;
  std::int64_t samples = 0;
  std::uint32_t status = 0;
  bool faulted = false;
};

PilPath run_pil_path(const Scenario& scenario, const RunRequest& request,
                     const ControllerSet& controllers) {
  const ScenarioLoop loop =
      describe_loop(scenario, scenario_cases(scenario).front(), request, controllers);
  std::vector<std::byte> encoded(closed_loop::kMaxEncodedBytes);
  encoded.resize(closed_loop::encode(loop.input, encoded));
  EXPECT_FALSE(encoded.empty());
  auto storage = std::make_unique<closed_loop::PilStorage>();
  EXPECT_TRUE(closed_loop::decode(encoded, storage->input));
  const closed_loop::PilResult result = closed_loop::run_decoded(*storage, hal::kFirmwareUnderflow,
                                                                 [](std::span<const std::byte>) {});
  PilPath path;
  write_window_metrics(result.window, storage->input.run.sample_rate_hz, path.metrics);
  path.samples = result.samples;
  path.status = result.status;
  path.faulted = result.fault == static_cast<std::uint32_t>(supervisor::State::kFault);
  return path;
}

// Returns the runner's metrics.
Metrics expect_same_loop(const std::string& label, const Scenario& scenario,
                         const RunRequest& request) {
  const ControllerSet controllers = builtin_controller(scenario.controller);
  const RunResult sim = run_case(scenario, scenario_cases(scenario).front(), request, controllers);
  const PilPath pil = run_pil_path(scenario, request, controllers);
  const Metrics& s = sim.metrics;
  const Metrics& p = pil.metrics;
  const std::string what = label + " " + request.numeric;
  EXPECT_EQ(pil.status, 0U) << what;
  // A real window, so equal indices are not two empty ones.
  EXPECT_EQ(s.window_samples, 20000) << what;  // samples 20000 ... 39999 of 40000
  EXPECT_GT(s.e_m_nm, 0.0) << what;
  EXPECT_EQ(pil.samples, s.samples) << what;
  EXPECT_EQ(p.window_samples, s.window_samples) << what;
  EXPECT_EQ(p.e_m_nm, s.e_m_nm) << what;
  EXPECT_EQ(p.l2_nm, s.l2_nm) << what;
  EXPECT_EQ(p.sat_u_m_v, s.sat_u_m_v) << what;
  EXPECT_EQ(p.saturated_fraction, s.saturated_fraction) << what;
  EXPECT_EQ(p.clipped_low_samples, s.clipped_low_samples) << what;
  EXPECT_EQ(p.clipped_high_samples, s.clipped_high_samples) << what;
  EXPECT_EQ(p.measured_e_m_nm, s.measured_e_m_nm) << what;
  EXPECT_EQ(p.u_min_v, s.u_min_v) << what;
  EXPECT_EQ(p.u_max_v, s.u_max_v) << what;
  EXPECT_EQ(p.e_m_t_s, s.e_m_t_s) << what;
  EXPECT_EQ(p.e_m_r_um, s.e_m_r_um) << what;
  EXPECT_EQ(p.e_m_signed_nm, s.e_m_signed_nm) << what;
  EXPECT_EQ(pil.faulted, !s.fault.empty()) << what << ": " << s.fault;
  return s;
}

RunRequest request(const std::string& numeric) {
  RunRequest r;
  r.aw = "robust";
  r.numeric = numeric;
  return r;
}

TEST(LoopCore, SimAndPilPathsGiveIdenticalMetrics) {
  for (const std::string numeric : {"f32", "q31"}) {
    for (const std::string name : {"table1-50hz", "table2-saturation", "fig12-50hz"}) {
      expect_same_loop(name, load_scenario(name), request(numeric));
    }
    RunRequest interference = request(numeric);
    interference.interference = true;
    expect_same_loop("table2-saturation interference", load_scenario("table2-saturation"),
                     interference);

    // A 240 nm count jump at 1.5 s (200 counts, within the supervisor's step limit): the loop
    // servoes the measured position, the true stage moves by the jump.
    Scenario jump = load_scenario("table2-saturation");
    jump.sensor.jump_at_s = 1.5;
    jump.sensor.jump_nm = 240.0;
    expect_same_loop("table2-saturation encoder jump", jump, request(numeric));

    // A lost encoder signal at 1.6 s: the supervisor faults and ramps the DAC to safe. The
    // runner goes on past |e| > 20 um, so both paths measure the whole window.
    Scenario lost = load_scenario("table2-saturation");
    lost.sensor.lost_from_s = 1.6;
    lost.sensor.lost_for_s = 0.01;
    RunRequest go_on = request(numeric);
    go_on.stop_at_error_limit = false;
    const Metrics faulted = expect_same_loop("table2-saturation encoder lost", lost, go_on);
    EXPECT_NE(faulted.fault.find("at t = 1.6"), std::string::npos) << faulted.fault;
  }
}

}  // namespace
}  // namespace nanoservo::sim

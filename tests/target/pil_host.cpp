// Host side of the processor-in-the-loop equivalence test. For one scenario it builds the
// plant set-up exactly as the simulator's runner does (same sim functions), writes the PIL
// input file, runs the MPS2 image under QEMU on it, runs the same pil_loop.hpp on the host, and
// requires the two result lines to be identical (every sample's DAC code, encoder reading,
// controller signals and plant position are hashed; the indices are exact bit patterns).
//
// Controller: the generated paper design when firmware/generated has it; until then the sim
// tests' fixture integral controller (tests/sim/fixture_controller.hpp), named in the output.
//
// Float environment: each side runs in its core's (hal/float_environment.hpp). The host board
// flushes subnormal floats as the Cortex-M4F does (FPSCR.FZ, set by the start-up code) and keeps
// gradual underflow for the Cortex-M3, whose float32 is libgcc soft-float without a flush mode.
//
// The scenario's [interference] (when enabled, or forced on by a trailing `interference`
// argument, like `nanoservo sim --interference`) runs as the firmware's test-signal injection
// on both sides.
//
// usage: target_pil_host <scenario> <f32|q31> <none|wp|robust> <qemu> <machine> <image> <work dir>
//        [interference]
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "controller_source.hpp"
#include "fixture_controller.hpp"
#include "nanoservo/blob/coefficient_blob.hpp"
#include "nanoservo/closed_loop/pil_run.hpp"
#include "nanoservo/hal/float_environment.hpp"
#include "nanoservo/sim/plant_setup.hpp"
#include "nanoservo/sim/stage_physics.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace {

using namespace nanoservo;

// Console (UART0) on stdout, telemetry (UART1) into `telemetry_file`.
std::string run_qemu(const std::string& qemu, const std::string& machine, const std::string& image,
                     const std::string& input, const std::string& telemetry_file, int& status) {
  const std::string command =
      "timeout 300 " + qemu + " -M " + machine +
      " -display none -monitor none -serial stdio -serial 'file:" + telemetry_file +
      "' -semihosting-config enable=on,target=native -kernel '" + image + "' -append '" + input +
      "' 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string output;
  if (pipe == nullptr) {
    status = -1;
    return output;
  }
  char buffer[4096];
  std::size_t n = 0;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) output.append(buffer, n);
  status = pclose(pipe);
  return output;
}

// mps2-an385 is the Cortex-M3 (no FPU), mps2-an386 the Cortex-M4F.
hal::Underflow underflow_of(const std::string& machine) {
  return machine == "mps2-an385" ? hal::Underflow::kGradual : hal::Underflow::kFlushToZero;
}

std::uint32_t mode_of(const std::string& aw) {
  if (aw == "none") return static_cast<std::uint32_t>(AntiwindupMode::kNone);
  if (aw == "wp") return static_cast<std::uint32_t>(AntiwindupMode::kWestonPostlethwaite);
  return static_cast<std::uint32_t>(AntiwindupMode::kRobust);
}

}  // namespace

int main(int argc, char** argv) {
  const bool force_interference = argc == 9 && std::string(argv[8]) == "interference";
  if (argc != 8 && !force_interference) {
    std::fprintf(stderr,
                 "usage: %s scenario f32|q31 none|wp|robust qemu machine image workdir "
                 "[interference]\n",
                 argv[0]);
    return 2;
  }
  const std::string numeric = argv[2];
  const sim::Scenario scenario = sim::load_scenario(argv[1]);
  const sim::CaseSpec spec = sim::scenario_cases(scenario).front();
  if (scenario.output_disturbance.enabled) {
    std::fprintf(stderr, "%s: output disturbances are not transferred to the target yet\n",
                 argv[1]);
    return 2;
  }
  const bool interference = force_interference || scenario.interference.enabled;

  // The plant, as sim/src/runner/run.cpp builds it for this case.
  const sim::BoucWenParameters hysteresis = sim::hysteresis_preset(scenario.stage.preset);
  const sim::HysteresisCalibration calibration =
      sim::calibrate_hysteresis(hysteresis, sim::kIdentifiedPhysics);
  sim::StagePhysics physics =
      sim::with_variation(sim::kIdentifiedPhysics, spec.resonance_scale, spec.damping_factor);
  physics = sim::with_load(physics, spec.load_g * 1e-3);
  physics = sim::calibrated_physics(physics, calibration);
  const double fs = scenario.sample_rate_hz;

  auto input = std::make_unique<pil::PilInput>();
  sim::PlantSetup& setup = input->plant;
  setup.matrices = sim::discretize(physics, 1.0 / fs, scenario.stage.sub_steps);
  setup.hysteresis = hysteresis;
  setup.initial = sim::rest_state(calibration);
  setup.dac.sigma1_v = scenario.actuator.sigma1_v;
  setup.dac.sigma2_v = scenario.actuator.sigma2_v;
  setup.encoder.resolution_m = scenario.sensor.resolution_nm * 1e-9;
  setup.encoder.noise_rms_m = scenario.sensor.noise_rms_nm * 1e-9;
  setup.encoder.noise_seed = scenario.sensor.seed;
  setup.encoder.zero_offset_m = calibration.zero_offset_m;

  pil::RunParameters& run = input->run;
  run.numeric = numeric == "q31" ? 1U : 0U;
  run.mode = mode_of(argv[3]);
  run.latch_next_tick = scenario.actuator.computation_delay ? 1U : 0U;
  run.total_samples = std::llround(scenario.duration_s * fs);
  run.window_first = std::llround(scenario.t0_s * fs);
  run.window_last = std::llround((scenario.t0_s + scenario.tf_s) * fs);
  run.sample_rate_hz = fs;
  run.um_per_count = scenario.sensor.resolution_nm * 1e-3;
  run.dac_full_scale_v = setup.dac.span_v;
  run.zero_offset_m = calibration.zero_offset_m;
  run.reference_amplitude_um = scenario.reference.amplitude_um;
  run.reference_offset_um = scenario.reference.offset_um;
  run.reference_frequency_hz = scenario.reference.frequency_hz;
  run.reference_phase_rad = scenario.reference.phase_rad;
  run.reference_ramp_samples =
      static_cast<std::uint32_t>(std::llround(scenario.reference.ramp_s * fs));
  if (interference) {  // as sim/src/runner/run.cpp configures the injection
    const sim::InterferenceSpec& d = scenario.interference;
    run.injection_shape = static_cast<std::uint32_t>(
        d.shape == "sine" ? reference::InjectionShape::kSine : reference::InjectionShape::kPulse);
    run.injection_amplitude_v = d.amplitude_v;
    run.injection_frequency_hz = d.frequency_hz;
    run.injection_width_s = d.width_s;
    run.injection_start_s = d.start_s;
  }

  sim::ControllerSet controllers;
  try {
    controllers = sim::builtin_controller(scenario.controller);
  } catch (const sim::ScenarioError&) {
    controllers = sim::testing::integral_controller();  // until the design is generated
  }
  ControllerF32 f32 = controllers.coefficients.f32;
  ControllerQ31 q31 = controllers.coefficients.q31;
  f32.sigma1_v = q31.sigma1_v = static_cast<float>(scenario.actuator.sigma1_v);
  f32.sigma2_v = q31.sigma2_v = static_cast<float>(scenario.actuator.sigma2_v);
  const blob::BlobResult serialized = blob::serialize_coefficient_blob(
      blob::BlobContents{&f32, &q31}, std::span<std::byte>(input->blob, pil::kMaxBlobBytes));
  if (!serialized.ok()) {
    std::fprintf(stderr, "cannot serialize the controller blob\n");
    return 2;
  }
  input->blob_size = static_cast<std::uint32_t>(serialized.size);

  std::vector<std::byte> encoded(pil::kMaxBlobBytes + 4096);
  const std::size_t size = pil::encode(*input, encoded);
  if (size == 0) {
    std::fprintf(stderr, "PIL input does not fit the target's buffer\n");
    return 2;
  }
  const std::filesystem::path work = argv[7];
  std::filesystem::create_directories(work);
  const std::filesystem::path file =
      work / (std::string(argv[1]) + "-" + numeric + "-" + argv[3] + "-" + argv[5] +
              (interference ? "-interference" : "") + ".pil");
  {
    std::ofstream out(file, std::ios::binary);
    out.write(reinterpret_cast<const char*>(encoded.data()), static_cast<std::streamsize>(size));
  }

  // Host run of the same input, decoded the way the target decodes it.
  auto decoded = std::make_unique<pil::PilInput>();
  if (!pil::decode(std::span<const std::byte>(encoded.data(), size), *decoded)) {
    std::fprintf(stderr, "PIL input does not decode on the host\n");
    return 2;
  }
  auto board = std::make_unique<sim::SimBoard>(decoded->plant, false, underflow_of(argv[5]));
  pil::PilResult host_result;
  if (numeric == "q31") {
    auto app = std::make_unique<pil::PilApp<Q31>>(*board);
    host_result = pil::run_pil<Q31>(*decoded, *board, *app, [](std::span<const std::byte>) {});
  } else {
    auto app = std::make_unique<pil::PilApp<F32>>(*board);
    host_result = pil::run_pil<F32>(*decoded, *board, *app, [](std::span<const std::byte>) {});
  }
  char host_line[512];
  pil::format_result(numeric == "q31" ? "q31" : "f32", host_result, host_line, sizeof host_line);

  int status = 0;
  const std::filesystem::path telemetry_file = file.string() + ".telemetry";
  const std::string target_line =
      run_qemu(argv[4], argv[5], argv[6], file.string(), telemetry_file.string(), status);
  const double l2_nm =
      host_result.window_samples > 0
          ? std::sqrt(host_result.sum_e2_um2 / static_cast<double>(host_result.window_samples)) *
                1e3
          : 0.0;
  std::printf("scenario %s, %s, aw %s, controller: %s, %s%s\n", argv[1], numeric.c_str(), argv[3],
              controllers.origin.c_str(), argv[5],
              interference ? ", interference injected ahead of the saturation" : "");
  std::printf("host:   %s", host_line);
  std::printf("target: %s", target_line.c_str());
  std::printf(
      "indices (host = target when the lines match): e_m = %.1f nm, L2[e] = %.1f nm, "
      "sat[u]_m = %.4f V, saturated samples %lld of %lld, final state %u\n",
      host_result.e_m_nm, l2_nm, host_result.sat_u_m_v,
      static_cast<long long>(host_result.saturated_samples),
      static_cast<long long>(host_result.window_samples), host_result.fault);
  if (status != 0) {
    std::printf("FAILED: the target run exited with status %d\n", status);
    return 1;
  }
  if (host_result.status != 0) {
    std::printf("FAILED: the loop could not start (status %u)\n", host_result.status);
    return 1;
  }
  // The UART1 capture must be exactly the stream the result line hashed.
  std::uint64_t file_hash = 14695981039346656037ULL;
  std::uint64_t file_bytes = 0;
  {
    std::ifstream telemetry(telemetry_file, std::ios::binary);
    char c = 0;
    while (telemetry.get(c)) {
      pil::hash_word(file_hash, static_cast<unsigned char>(c), 1);
      ++file_bytes;
    }
  }
  std::printf("telemetry over UART1: %llu bytes in %s\n",
              static_cast<unsigned long long>(file_bytes), telemetry_file.string().c_str());
  if (file_bytes != host_result.telemetry_bytes || file_hash != host_result.telemetry_hash) {
    std::printf("FAILED: the UART telemetry stream differs from the host's frames\n");
    return 1;
  }
  if (host_result.telemetry_bytes == 0) {
    std::printf("FAILED: no telemetry frames\n");
    return 1;
  }
  if (target_line != host_line) {
    std::printf("FAILED: host and target differ\n");
    return 1;
  }
  std::printf("host and target bit-identical over %lld samples\n",
              static_cast<long long>(host_result.samples));
  return 0;
}

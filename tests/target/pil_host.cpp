// Host side of the processor-in-the-loop equivalence test. For one scenario it describes the
// run with the simulator's own mapping (scenario_loop.hpp: the same description `nanoservo sim`
// runs), writes it as the PIL input file (wire_format.hpp), runs the MPS2 image under QEMU on
// it, runs the same closed loop (pil_run.hpp) on the host from the decoded file, and requires
// the two result lines to be identical (every sample's DAC code, encoder reading, controller
// signals and plant position are hashed; the indices are exact bit patterns).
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
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "controller_source.hpp"
#include "nanoservo/closed_loop/pil_run.hpp"
#include "nanoservo/closed_loop/wire_format.hpp"
#include "nanoservo/hal/float_environment.hpp"
#include "run.hpp"
#include "scenario.hpp"
#include "scenario_loop.hpp"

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

// The UART1 capture must be exactly the stream the result line hashed.
bool telemetry_matches(const std::filesystem::path& telemetry_file,
                       const closed_loop::PilResult& host) {
  std::uint64_t file_hash = 14695981039346656037ULL;
  std::uint64_t file_bytes = 0;
  {
    std::ifstream telemetry(telemetry_file, std::ios::binary);
    char c = 0;
    while (telemetry.get(c)) {
      closed_loop::hash_word(file_hash, static_cast<unsigned char>(c), 1);
      ++file_bytes;
    }
  }
  std::printf("telemetry over UART1: %llu bytes in %s\n",
              static_cast<unsigned long long>(file_bytes), telemetry_file.string().c_str());
  if (file_bytes != host.telemetry_bytes || file_hash != host.telemetry_hash) {
    std::printf("FAILED: the UART telemetry stream differs from the host's frames\n");
    return false;
  }
  if (host.telemetry_bytes == 0) {
    std::printf("FAILED: no telemetry frames\n");
    return false;
  }
  return true;
}

void print_indices(const closed_loop::PilResult& host, double sample_rate_hz) {
  sim::Metrics m;
  sim::write_window_metrics(host.window, sample_rate_hz, m);
  std::printf(
      "indices (host = target when the lines match): e_m = %.1f nm, L2[e] = %.1f nm, "
      "sat[u]_m = %.4f V, saturated samples %lld of %lld, final state %u\n",
      m.e_m_nm, m.l2_nm, m.sat_u_m_v, static_cast<long long>(host.window.saturated_samples),
      static_cast<long long>(host.window.window_samples), host.fault);
}

// The scenario's nominal case as `nanoservo sim` describes it, encoded for the target.
std::vector<std::byte> encode_scenario(const sim::Scenario& scenario,
                                       const sim::RunRequest& request,
                                       const sim::ControllerSet& controllers) {
  const sim::ScenarioLoop loop =
      sim::describe_loop(scenario, sim::scenario_cases(scenario).front(), request, controllers);
  std::vector<std::byte> encoded(closed_loop::kMaxEncodedBytes);
  encoded.resize(closed_loop::encode(loop.input, encoded));
  return encoded;
}

int compare(int argc, char** argv) {
  const bool force_interference = argc == 9 && std::string(argv[8]) == "interference";
  const std::string numeric = argv[2];
  const sim::Scenario scenario = sim::load_scenario(argv[1]);
  if (scenario.output_disturbance.enabled) {
    std::fprintf(stderr, "%s: output disturbances are not transferred to the target\n", argv[1]);
    return 2;
  }
  sim::RunRequest request;
  request.aw = argv[3];
  request.numeric = numeric;
  request.interference = force_interference;
  request.keep_trace = false;
  const sim::ControllerSet controllers = sim::builtin_controller(scenario.controller);
  const std::vector<std::byte> encoded = encode_scenario(scenario, request, controllers);
  if (encoded.empty()) {
    std::fprintf(stderr, "PIL input does not fit the target's buffer\n");
    return 2;
  }
  const bool interference = force_interference || scenario.interference.enabled;
  const std::filesystem::path work = argv[7];
  std::filesystem::create_directories(work);
  const std::filesystem::path file =
      work / (std::string(argv[1]) + "-" + numeric + "-" + argv[3] + "-" + argv[5] +
              (interference ? "-interference" : "") + ".pil");
  {
    std::ofstream out(file, std::ios::binary);
    out.write(reinterpret_cast<const char*>(encoded.data()),
              static_cast<std::streamsize>(encoded.size()));
  }

  // Host run of the same input, decoded and run the way the target image does it.
  auto storage = std::make_unique<closed_loop::PilStorage>();
  if (!closed_loop::decode(encoded, storage->input)) {
    std::fprintf(stderr, "PIL input does not decode on the host\n");
    return 2;
  }
  const closed_loop::PilResult host_result =
      closed_loop::run_decoded(*storage, underflow_of(argv[5]), [](std::span<const std::byte>) {});
  char host_line[512];
  closed_loop::format_result(numeric == "q31" ? "q31" : "f32", host_result, host_line,
                             sizeof host_line);

  int status = 0;
  const std::filesystem::path telemetry_file = file.string() + ".telemetry";
  const std::string target_line =
      run_qemu(argv[4], argv[5], argv[6], file.string(), telemetry_file.string(), status);
  std::printf("scenario %s, %s, aw %s, controller: %s, %s%s\n", argv[1], numeric.c_str(), argv[3],
              controllers.origin.c_str(), argv[5],
              interference ? ", interference injected ahead of the saturation" : "");
  std::printf("host:   %s", host_line);
  std::printf("target: %s", target_line.c_str());
  print_indices(host_result, storage->input.run.sample_rate_hz);
  if (status != 0) {
    std::printf("FAILED: the target run exited with status %d\n", status);
    return 1;
  }
  if (host_result.status != 0) {
    std::printf("FAILED: the loop could not start (status %u)\n", host_result.status);
    return 1;
  }
  if (!telemetry_matches(telemetry_file, host_result)) return 1;
  if (target_line != host_line) {
    std::printf("FAILED: host and target differ\n");
    return 1;
  }
  std::printf("host and target bit-identical over %lld samples\n",
              static_cast<long long>(host_result.samples));
  return 0;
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
  try {
    return compare(argc, argv);
  } catch (const sim::ScenarioError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}

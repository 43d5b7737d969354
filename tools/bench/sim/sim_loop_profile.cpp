// Profiling driver for callgrind (instruction counts per simulated sample, per stage):
//   valgrind --tool=callgrind --toggle-collect='*profiled_*' sim_loop_profile WHAT N
// WHAT: plant | f32-none | f32-wp | f32-robust | q31-none | q31-wp | q31-robust, each also with
// a -fixed suffix (the controller built for the generated design's layout). N samples run
// inside the profiled_* function after a 2000-sample warm-up outside it, so the collected
// instruction count divided by N is the cost of one sample. Not a timing tool (timings:
// sim_loop_bench).
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "closed_loop_fixture.hpp"
#include "fixed_layout_app.hpp"  // sim/src/runner

namespace nanoservo::sim::bench {
namespace {

// The plant driven by the open-loop 50 Hz full-stroke command (as BM_PlantSample).
[[gnu::noinline]] void profiled_plant(SimulatedPlant& plant,
                                      const std::vector<std::uint32_t>& codes, long n) {
  std::size_t k = 0;
  for (long i = 0; i < n; ++i) {
    const app::EncoderSample s = plant.read_encoder();
    asm volatile("" : : "r"(s.count) : "memory");
    plant.advance(codes[k]);
    k = k + 1 == codes.size() ? 0 : k + 1;
  }
}

template <class Loop>
[[gnu::noinline]] void profiled_loop(Loop& loop, long n) {
  for (long i = 0; i < n; ++i) loop.step();
}

template <class App>
int run_loop(AntiwindupMode mode, long n) {
  ClosedLoop<App> loop;
  if (!loop.start(bench_controller(), mode)) {
    std::fprintf(stderr, "ServoApp set-up failed\n");
    return 1;
  }
  profiled_loop(loop, 2000);  // warm-up (not collected: toggle on the outer call only counts)
  profiled_loop(loop, n);
  std::printf("tracking at end: %d\n", loop.tracking() ? 1 : 0);
  return 0;
}

}  // namespace
}  // namespace nanoservo::sim::bench

namespace {

constexpr const char* kUsage =
    "usage: sim_loop_profile WHAT N\n"
    "  WHAT  plant, or {f32,q31}-{none,wp,robust}, optionally with -fixed (the controller\n"
    "        built for the generated design's layout)\n"
    "  N     samples to run inside the profiled_* function, a whole number >= 1\n"
    "  valgrind --tool=callgrind --toggle-collect='*profiled_*' sim_loop_profile WHAT N\n";

struct LoopChoice {
  bool q31 = false;
  bool fixed = false;
  nanoservo::AntiwindupMode mode = nanoservo::AntiwindupMode::kRobust;
};

// WHAT other than "plant" as {f32,q31}-{none,wp,robust}[-fixed]; false for anything else.
bool parse_loop(std::string what, LoopChoice& choice) {
  choice.fixed = what.ends_with("-fixed");
  if (choice.fixed) what.resize(what.size() - 6);
  if (what.starts_with("f32-")) {
    choice.q31 = false;
  } else if (what.starts_with("q31-")) {
    choice.q31 = true;
  } else {
    return false;
  }
  const std::string aw = what.substr(4);
  if (aw == "none") {
    choice.mode = nanoservo::AntiwindupMode::kNone;
  } else if (aw == "wp") {
    choice.mode = nanoservo::AntiwindupMode::kWestonPostlethwaite;
  } else if (aw == "robust") {
    choice.mode = nanoservo::AntiwindupMode::kRobust;
  } else {
    return false;
  }
  return true;
}

// N as a whole number in [1, 10^9]; false for anything else (empty, signs, trailing text).
bool parse_samples(const char* text, long& n) {
  char* end = nullptr;
  errno = 0;
  const long value = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || errno != 0 || value < 1 || value > 1000000000L) return false;
  n = value;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace nanoservo;
  using namespace nanoservo::sim;
  using namespace nanoservo::sim::bench;
  if (argc == 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (argc != 3) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string what = argv[1];
  long n = 0;
  if (!parse_samples(argv[2], n)) {
    std::fprintf(stderr, "sim_loop_profile: error: N '%s' is not a whole number from 1 to 1e9\n",
                 argv[2]);
    return 2;
  }
  if (what == "plant") {
    sim::SimulatedPlant plant(paper_stage());
    profiled_plant(plant, full_stroke_50hz_codes(), n);
    return 0;
  }
  LoopChoice c;
  if (!parse_loop(what, c)) {
    std::fprintf(stderr,
                 "sim_loop_profile: error: WHAT '%s' is not plant or "
                 "{f32,q31}-{none,wp,robust}[-fixed]\n",
                 what.c_str());
    return 2;
  }
  if (!c.q31) {
    return c.fixed ? run_loop<FixedLayoutApp<F32>>(c.mode, n)
                   : run_loop<AnyLayoutApp<F32>>(c.mode, n);
  }
  return c.fixed ? run_loop<FixedLayoutApp<Q31>>(c.mode, n)
                 : run_loop<AnyLayoutApp<Q31>>(c.mode, n);
}

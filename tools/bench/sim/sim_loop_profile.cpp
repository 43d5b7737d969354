// Profiling driver for callgrind (instruction counts per simulated sample, per stage):
//   valgrind --tool=callgrind --toggle-collect='*profiled_*' sim_loop_profile WHAT N
// WHAT: plant | f32-none | f32-wp | f32-robust | q31-none | q31-wp | q31-robust, each also with
// a -fixed suffix (the controller built for the generated design's layout). N samples run
// inside the profiled_* function after a 2000-sample warm-up outside it, so the collected
// instruction count divided by N is the cost of one sample. Not a timing tool (timings:
// sim_loop_bench).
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
    const hal::EncoderSample s = plant.read_encoder();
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

int main(int argc, char** argv) {
  using namespace nanoservo;
  using namespace nanoservo::sim;
  using namespace nanoservo::sim::bench;
  if (argc != 3) {
    std::fprintf(stderr, "usage: sim_loop_profile WHAT N (see the header comment)\n");
    return 2;
  }
  const std::string what = argv[1];
  const long n = std::atol(argv[2]);
  if (what == "plant") {
    sim::SimulatedPlant plant(paper_stage());
    profiled_plant(plant, full_stroke_50hz_codes(), n);
    return 0;
  }
  const bool fixed = what.ends_with("-fixed");
  const std::string base = fixed ? what.substr(0, what.size() - 6) : what;
  const std::string aw = base.substr(4);
  const AntiwindupMode mode = aw == "none" ? AntiwindupMode::kNone
                              : aw == "wp" ? AntiwindupMode::kWestonPostlethwaite
                                           : AntiwindupMode::kRobust;
  if (base.starts_with("f32")) {
    return fixed ? run_loop<FixedLayoutApp<F32>>(mode, n) : run_loop<AnyLayoutApp<F32>>(mode, n);
  }
  return fixed ? run_loop<FixedLayoutApp<Q31>>(mode, n) : run_loop<AnyLayoutApp<Q31>>(mode, n);
}

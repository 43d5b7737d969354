// identify_synthetic_frf OUT.csv [LOAD_G RESONANCE_SCALE DAMPING_SCALE [POINTS]]: frf.csv as
// the simulated board measures it (synthetic_frf.hpp), for the command-line tests of
// `nanoservo identify` (tests/cli: identify.*).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "synthetic_frf.hpp"

int main(int argc, char** argv) {
  if (argc != 2 && argc != 5 && argc != 6) {
    std::fprintf(stderr,
                 "usage: identify_synthetic_frf OUT.csv [LOAD_G RESONANCE_SCALE DAMPING_SCALE "
                 "[POINTS]]\n");
    return 2;
  }
  try {
    nanoservo::sim::StageVariation v;
    nanoservo::identify::testing::SyntheticExcitation e;
    if (argc >= 5) {
      v.load_g = std::stod(argv[2]);
      v.resonance_scale = std::stod(argv[3]);
      v.damping_scale = std::stod(argv[4]);
    }
    if (argc == 6) e.points = std::stoi(argv[5]);
    nanoservo::identify::write_frf_csv(std::string(argv[1]),
                                       nanoservo::identify::testing::synthetic_frf(v, e));
  } catch (const std::exception& error) {
    std::fprintf(stderr, "identify_synthetic_frf: %s\n", error.what());
    return 2;
  }
  return 0;
}

#pragma once
// Frequency-response data measured as the board measures it, on the host: the simulator's
// stage (linear by default) (SimulatedPlant: exact ZOH matrices, the 20-bit DAC, the 1.2 nm encoder
// with its 0.3 nm noise) driven in the virtual board's tick order (the code computed at tick k
// drives the period [(k+1)T, (k+2)T); y[k] is the reading at kT), a stepped sine about a bias, and
// the single-bin lock-in of u and y over whole periods in sub-blocks (frf_csv.hpp's
// conventions).
#include <cstdint>
#include <string>

#include "nanoservo/identify/fit/frf_csv.hpp"
#include "nanoservo/sim/plant_setup.hpp"

namespace nanoservo::identify::testing {

struct SyntheticExcitation {
  double first_hz = 20.0;
  double last_hz = 4900.0;  // not f_s/4 (tools/design/README.md, "Plant identification")
  int points = 40;
  double bias_v = 3.4;       // about mid-stroke
  double amplitude_v = 0.5;  // 36 um peak-to-peak at low frequency
  double settle_s = 0.1;     // > 15 time constants of the slowest mode of the three plants
  double block_s = 0.05;     // one sub-block, whole periods (the frequency rounded to them)
  int blocks = 8;
  std::uint64_t seed = 0x5EED5EEDULL;
  double encoder_noise_rms_m = 0.3e-9;
  std::string preset = "linear";  // the stage preset: linear, paper (hysteresis), stress
};

[[nodiscard]] FrfData synthetic_frf(const sim::StageVariation& variation,
                                    const SyntheticExcitation& excitation = {});

}  // namespace nanoservo::identify::testing

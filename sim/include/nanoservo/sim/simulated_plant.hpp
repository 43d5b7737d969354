#pragma once
// One sample of the whole simulated plant: DAC code -> interference + saturation -> ZOH drive
// of the stage ((31): Bouc-Wen H(q) of the piezo voltage subtracted ahead of the electrical
// pole, exact linear part) -> output disturbance ->
// encoder. Everything is precomputed on the host (plant_setup.hpp); this part is heap-free,
// exception-free and libm-free so the MCU runs it unchanged.
#include <cstdint>

#include "nanoservo/app/board.hpp"
#include "nanoservo/sim/actuator_model.hpp"
#include "nanoservo/sim/discrete_stage.hpp"
#include "nanoservo/sim/encoder_model.hpp"
#include "nanoservo/sim/periodic_signal.hpp"

namespace nanoservo::sim {

struct PlantSetup {
  DiscreteStageMatrices matrices{};
  BoucWenParameters hysteresis{};
  StageState initial{};
  DacParameters dac{};
  EncoderParameters encoder{};
  PeriodicSignal interference_v{};  // added to the DAC output before the saturation
  PeriodicSignal output_disturbance_m{};
};

// What happened in the last period, for traces and metrics.
struct PlantSample {
  double drive_v = 0.0;  // what the amplifier applied (after interference, saturation)
  double interference_v = 0.0;
  double position_m = 0.0;  // physical position at the start of the period, incl. disturbance
  double hysteresis_v = 0.0;
};

class SimulatedPlant {
 public:
  constexpr SimulatedPlant() = default;
  constexpr explicit SimulatedPlant(const PlantSetup& s)
      : stage_(s.matrices, s.hysteresis, s.initial),
        actuator_(s.dac),
        encoder_(s.encoder),
        interference_(s.interference_v),
        output_disturbance_(s.output_disturbance_m) {
    sample_position();
  }

  // The encoder reading at the current sampling instant n.
  [[nodiscard]] constexpr app::EncoderSample read_encoder() {
    return encoder_.sample(position_m_, n_);
  }

  // Holds the DAC code over [nT, (n+1)T) and advances to the next instant. Always inlined:
  // GCC kept it an out-of-line call from SimBoard, and inlined the closed loop executes 7-8
  // fewer instructions per sample (call, frame, reloads); the stage's rare sub-step path stays
  // out of line (discrete_stage.hpp).
  [[gnu::always_inline]] void advance(std::uint32_t dac_code) {
    last_.interference_v = interference_.next(n_);
    last_.drive_v = actuator_.drive(dac_code, last_.interference_v);
    last_.position_m = position_m_;
    stage_.step(last_.drive_v);
    last_.hysteresis_v = stage_.state().h;
    ++n_;
    sample_position();
  }

  [[nodiscard]] constexpr std::int64_t sample_index() const { return n_; }
  [[nodiscard]] constexpr double position_m() const { return position_m_; }
  [[nodiscard]] constexpr const PlantSample& last() const { return last_; }
  [[nodiscard]] constexpr const DiscreteStage& stage() const { return stage_; }
  [[nodiscard]] constexpr const ActuatorModel& actuator() const { return actuator_; }
  [[nodiscard]] constexpr const EncoderModel& encoder() const { return encoder_; }

 private:
  constexpr void sample_position() {
    position_m_ = stage_.position_m() + output_disturbance_.next(n_);
  }

  DiscreteStage stage_{};
  ActuatorModel actuator_{};
  EncoderModel encoder_{};
  PeriodicSignal interference_{};
  PeriodicSignal output_disturbance_{};
  std::int64_t n_ = 0;
  double position_m_ = 0.0;
  PlantSample last_{};
};

}  // namespace nanoservo::sim

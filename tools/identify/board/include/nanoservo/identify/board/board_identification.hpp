#pragma once
// The board side of `nanoservo identify --port`: the excitation plan the firmware's identify
// mode runs (firmware/identify/README.md), its run over the link (firmware/link/README.md,
// "Identification") and its results as the frf.csv rows the fit reads (frf_csv.hpp).
#include <chrono>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "nanoservo/board/board_session.hpp"
#include "nanoservo/identify/fit/frf_csv.hpp"
#include "nanoservo/link/messages.hpp"

namespace nanoservo::identify {

// The excitation, as the options of `nanoservo identify --port` set it.
struct Excitation {
  unsigned points = 40;
  double f_min_hz = 20.0;
  double f_max_hz = 4900.0;  // below fs/4, where a third harmonic aliases onto the bin
  double amplitude_v = 0.2;
  double amplitude2_v = 0.8;  // the linearity check's (4 x amplitude_v); 0: one amplitude
  double bias_v = 3.0;
  bool closed_loop = false;
  double settle_s = 0.03;
  unsigned settle_periods = 2;
  double block_s = 0.02;
  unsigned blocks = 8;
  double ramp_s = 0.1;
  double linearity_threshold = 0.005;  // |G(a2)|/|G(a1)| − 1 beyond it is flagged
};

// A point's gain change is flagged beyond the threshold and beyond kLinearitySigmas of its own
// noise, σ_L = √((σ1/|G1|)² + (σ2/|G2|)²): with E|ĝ − g|² = σ² a complex Gaussian error
// passes 5 σ with probability e^−25 (section "Plant identification", "Linearity check").
inline constexpr double kLinearitySigmas = 5.0;
double linearity_bound(const Excitation& e, double sigma);

// The plant the host expects (the template design file's), for the firmware's travel check:
// the static gain b0/a0 and the peak gain over the plan times a margin that covers the stages
// the identification must handle (a 15 % lower resonance with 60 % of the damping raises the
// peak by 1/0.6; the margin is 2).
struct PlantGuess {
  double a2 = 0.0;
  double a1 = 0.0;
  double a0 = 0.0;
  double b0 = 0.0;
};
inline constexpr double kPeakGainMargin = 2.0;

// The link payloads of a plan: the header and the frequencies (log-spaced, f_min … f_max).
struct PlanFrames {
  link::IdentifyPlanRequest header;
  std::vector<float> frequencies_hz;
};
// Throws std::invalid_argument naming the option for an excitation no board would take.
PlanFrames plan_frames(const Excitation& e, const PlantGuess& plant);

// One point as the host received it (both amplitudes when the plan has two).
struct MeasuredPoint {
  identify::PointResult first;
  std::optional<identify::PointResult> second;
};

// Progress per point: index, count, the point, its linearity (if two amplitudes), board time.
using PointProgress = std::function<void(std::size_t index, std::size_t count,
                                         const FrfPoint& point, double board_time_s)>;

// A run that ended at a point before the last (a fault, the watchdog, a stop).
class RunAborted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// The board refused the plan (the drive or travel envelope, a bad plan): the board's reason.
class PlanRefused : public std::runtime_error {
 public:
  explicit PlanRefused(const std::string& what, link::Reason why = link::Reason::kNone)
      : std::runtime_error(what), reason(why) {}
  link::Reason reason;
};
// Ctrl-C: the board was stopped.
class RunInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One point of the linearity check: its index, |G(a2)|/|G(a1)| − 1, σ_L, and the verdict.
struct LinearityPoint {
  std::size_t point = 0;
  double change = 0.0;
  double sigma = 0.0;
  bool flagged = false;
};

struct BoardMeasurement {
  FrfData data;
  double board_time_s = 0.0;              // the plans', as the board announced them
  std::vector<LinearityPoint> linearity;  // the points measured at the second amplitude
  std::string linearity_refusal;          // the board's last refusal of a linearity plan
  double loop_rate_hz = 0.0;
  std::size_t flagged() const;
};

// Runs the plan at the first amplitude, then (amplitude2_v > 0) the linearity check's plan at
// the second over the leading points the encoder-jump bound and the board's drive and travel
// checks admit, and returns the frf.csv rows (the fit takes the first amplitude's). `interrupted`
// is polled between reads; when it says so the board is stopped and RunInterrupted thrown. Throws
// PlanRefused, RunAborted, and the session's NoResponse, PortLost, VersionMismatch.
BoardMeasurement measure_on_board(board::BoardSession& session, const Excitation& e,
                                  const PlantGuess& plant, const PointProgress& progress,
                                  const std::function<bool()>& interrupted);

// One line: the points checked, the flagged frequencies, the amplitude the model is valid for
// (the progress summary and a comment of frf.csv and fit.json).
std::string linearity_summary(const Excitation& e, const BoardMeasurement& m);

// A received point (and its second amplitude) as an frf.csv row: G = Y/U in m/V, the noise
// floored at the float32 resolution of the stored values (2^-24 |G|: a measurement without
// scatter still has a positive standard error).
FrfPoint frf_point(const MeasuredPoint& p, double loop_rate_hz);

}  // namespace nanoservo::identify

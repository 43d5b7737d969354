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
  double amplitude2_v = 0.1;  // the linearity check's; 0: one amplitude
  double bias_v = 3.0;
  bool closed_loop = false;
  double settle_s = 0.03;
  unsigned settle_periods = 2;
  double block_s = 0.02;
  unsigned blocks = 8;
  double ramp_s = 0.1;
  double linearity_threshold = 0.02;  // |G(a2)|/|G(a1)| − 1 beyond it is flagged
};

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
  using std::runtime_error::runtime_error;
};
// Ctrl-C: the board was stopped.
class RunInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BoardMeasurement {
  FrfData data;
  double board_time_s = 0.0;  // the plan's, as the board announced it
  std::size_t flagged = 0;    // points whose linearity passes the threshold
  double loop_rate_hz = 0.0;
};

// Loads the plan, starts it, reads every point as it completes (the reads are the link
// watchdog's keepalive), and returns the frf.csv rows. `interrupted` is polled between reads;
// when it says so the board is stopped and RunInterrupted thrown. Throws PlanRefused,
// RunAborted, and the session's NoResponse, PortLost, VersionMismatch.
BoardMeasurement measure_on_board(board::BoardSession& session, const Excitation& e,
                                  const PlantGuess& plant, const PointProgress& progress,
                                  const std::function<bool()>& interrupted);

// A received point (and its second amplitude) as an frf.csv row: G = Y/U in m/V, the noise
// floored at the float32 resolution of the stored values (2^-24 |G|: a measurement without
// scatter still has a positive standard error).
FrfPoint frf_point(const MeasuredPoint& p, double loop_rate_hz);

}  // namespace nanoservo::identify

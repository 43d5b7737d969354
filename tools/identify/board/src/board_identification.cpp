#include "nanoservo/identify/board/board_identification.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <thread>

#include "nanoservo/link/describe_response.hpp"
#include "nanoservo/supervisor/supervisor.hpp"

namespace nanoservo::identify {
namespace {

using link::CommandId;
using link::Status;

std::complex<double> plant_at(const PlantGuess& p, double hz) {
  const std::complex<double> s(0.0, 2.0 * std::numbers::pi * hz);
  return p.b0 / (((s + p.a2) * s + p.a1) * s + p.a0);
}

// |G| over the plan's band (and an octave beyond each end), µm/V: the travel check's bound.
double peak_gain_um_per_v(const PlantGuess& p, double f_min, double f_max) {
  double peak = 0.0;
  constexpr int kSteps = 2000;
  for (int i = 0; i <= kSteps; ++i) {
    const double hz = f_min / 2.0 * std::pow(4.0 * f_max / f_min, i / double{kSteps});
    peak = std::max(peak, std::abs(plant_at(p, hz)));
  }
  return peak * 1e6;
}

void check_positive(const char* option, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string(option) + ": must be a positive number");
  }
}

void expect_ok(const link::Response& r, CommandId id) {
  if (r.header.status != Status::kOk) {
    throw PlanRefused(std::string(link::to_string(id)) + ": " + link::describe(r), r.header.reason);
  }
}

template <class Message>
Message decoded(const link::Response& r, CommandId id) {
  Message m;
  if (!link::decode_message(r.payload(), m)) {
    throw PlanRefused(std::string(link::to_string(id)) + ": the board's answer (" +
                      std::to_string(r.size) + " bytes) is not its payload");
  }
  return m;
}

void load_plan(board::BoardSession& s, const PlanFrames& frames) {
  expect_ok(s.request(CommandId::kIdentifyPlan, frames.header), CommandId::kIdentifyPlan);
  for (std::size_t first = 0; first < frames.frequencies_hz.size();
       first += link::kMaxFrequenciesPerFrame) {
    link::IdentifyFrequencies f;
    f.first = static_cast<std::uint8_t>(first);
    const std::size_t n =
        std::min(link::kMaxFrequenciesPerFrame, frames.frequencies_hz.size() - first);
    f.count = static_cast<std::uint8_t>(n);
    std::copy_n(frames.frequencies_hz.begin() + static_cast<std::ptrdiff_t>(first), n,
                f.hz.begin());
    expect_ok(s.request(CommandId::kIdentifyFrequencies, f), CommandId::kIdentifyFrequencies);
  }
}

// Stops the board and waits until it is no longer armed (the supervisor's ramp is then under
// way or done).
void stop_board(board::BoardSession& s) {
  static_cast<void>(s.request(CommandId::kStop));
  for (int i = 0; i < 250; ++i) {
    link::StatusInfo st;
    if (!link::decode_message(s.request(CommandId::kStatus).payload(), st)) return;
    if (st.state != static_cast<std::uint8_t>(supervisor::State::kArming) &&
        st.state != static_cast<std::uint8_t>(supervisor::State::kTracking)) {
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::string describe_excitation(const Excitation& e) {
  char text[320];
  std::snprintf(
      text, sizeof text,
      "excitation: stepped sine, %u points log-spaced %g-%g Hz, amplitude %g V%s, "
      "%s; blocks of >= %g s (whole periods), %u per point, settling >= %g s and %u "
      "periods",
      e.points, e.f_min_hz, e.f_max_hz, e.amplitude_v,
      e.amplitude2_v > 0.0
          ? (" (linearity at " + std::to_string(e.amplitude2_v).substr(0, 5) + " V)").c_str()
          : "",
      e.closed_loop ? "closed loop (injected at the plant input)"
                    : ("open loop about " + std::to_string(e.bias_v).substr(0, 5) + " V").c_str(),
      e.block_s, e.blocks, e.settle_s, e.settle_periods);
  return text;
}

std::vector<std::string> comments(const Excitation& e, const link::HelloInfo& h) {
  char board[200];
  std::snprintf(board, sizeof board, "board: %.*s, %s, loop %g Hz, link protocol %u",
                static_cast<int>(h.firmware_id.size), h.firmware_id.chars.data(),
                h.numeric == 1 ? "q31" : "f32", static_cast<double>(h.loop_rate_hz),
                h.protocol_version);
  return {describe_excitation(e), board,
          "lock-in: int64 sums of the DAC codes and encoder counts times a Q23 unit sine "
          "(firmware/identify/README.md, Accuracy), points stored in float32; G = Y/U raw, u the "
          "code of tick k, y the encoder count of tick k"};
}

}  // namespace

PlanFrames plan_frames(const Excitation& e, const PlantGuess& plant) {
  if (e.points < 2 || e.points > identify::kMaxPoints) {
    throw std::invalid_argument("--points " + std::to_string(e.points) + ": must be 2 to " +
                                std::to_string(identify::kMaxPoints));
  }
  check_positive("--f-min", e.f_min_hz);
  check_positive("--f-max", e.f_max_hz);
  if (!(e.f_max_hz > e.f_min_hz)) throw std::invalid_argument("--f-max: must be above --f-min");
  check_positive("--amplitude", e.amplitude_v);
  if (!(e.amplitude2_v >= 0.0) || !std::isfinite(e.amplitude2_v) ||
      e.amplitude2_v == e.amplitude_v) {
    throw std::invalid_argument("--amplitude2: must be 0 (none) or differ from --amplitude");
  }
  if (!(e.bias_v >= 0.0) || !std::isfinite(e.bias_v)) {
    throw std::invalid_argument("--bias: must be 0 V or more");
  }
  PlanFrames f;
  identify::PlanHeader& h = f.header.header;
  h.closed_loop = e.closed_loop ? 1 : 0;
  h.bias_v = static_cast<float>(e.bias_v);
  h.amplitude_v = static_cast<float>(e.amplitude_v);
  h.amplitude2_v = static_cast<float>(e.amplitude2_v);
  h.dc_gain_um_per_v = static_cast<float>(plant.b0 / plant.a0 * 1e6);
  h.peak_gain_um_per_v =
      static_cast<float>(kPeakGainMargin * peak_gain_um_per_v(plant, e.f_min_hz, e.f_max_hz));
  h.settle_s = static_cast<float>(e.settle_s);
  h.settle_periods = static_cast<std::uint16_t>(e.settle_periods);
  h.block_s = static_cast<float>(e.block_s);
  h.blocks = static_cast<std::uint8_t>(e.blocks);
  h.ramp_s = static_cast<float>(e.ramp_s);
  h.points = static_cast<std::uint8_t>(e.points);
  for (unsigned i = 0; i < e.points; ++i) {
    const double hz = e.f_min_hz * std::pow(e.f_max_hz / e.f_min_hz, i / double(e.points - 1));
    f.frequencies_hz.push_back(static_cast<float>(hz));
  }
  return f;
}

FrfPoint frf_point(const MeasuredPoint& p, double loop_rate_hz) {
  const identify::PointResult& r = p.first;
  FrfPoint out;
  const double periods_per_block = static_cast<double>(r.periods) / r.blocks;
  out.frequency_hz = periods_per_block * loop_rate_hz / r.block_samples;
  out.amplitude_v = static_cast<double>(r.amplitude_v);
  out.u = {static_cast<double>(r.u_re), static_cast<double>(r.u_im)};
  out.y = std::complex<double>(static_cast<double>(r.y_re), static_cast<double>(r.y_im)) * 1e-6;
  out.g = out.y / out.u;
  out.g_sigma = std::max(static_cast<double>(r.g_sigma) * 1e-6, std::abs(out.g) * 0x1p-24);
  out.distortion = static_cast<double>(r.distortion);
  out.periods = static_cast<long>(r.periods);
  if (p.second) {
    const identify::PointResult& s = *p.second;
    const std::complex<double> g2 =
        std::complex<double>(static_cast<double>(s.y_re), static_cast<double>(s.y_im)) * 1e-6 /
        std::complex<double>(static_cast<double>(s.u_re), static_cast<double>(s.u_im));
    out.linearity = std::abs(g2) / std::abs(out.g) - 1.0;
  }
  return out;
}

namespace {

// Loads and starts a plan, then reads every point as it completes (the reads are the link
// watchdog's keepalive); `each` sees each result. Returns the plan's board time.
double run_plan(board::BoardSession& s, const PlanFrames& frames, double loop_rate_hz,
                const std::function<void(const identify::PointResult&)>& each,
                const std::function<bool()>& interrupted) {
  load_plan(s, frames);
  const link::Response start = s.request(CommandId::kIdentifyStart);
  expect_ok(start, CommandId::kIdentifyStart);
  const auto info = decoded<link::IdentifyStartInfo>(start, CommandId::kIdentifyStart);
  const std::size_t points = frames.frequencies_hz.size();
  std::uint16_t received = 0;
  while (received < info.segments) {
    if (interrupted()) {
      stop_board(s);
      throw RunInterrupted("interrupted at point " + std::to_string(received + 1) + " of " +
                           std::to_string(points) + ": the board stopped");
    }
    const link::Response r =
        s.request(CommandId::kIdentifyRead, link::IdentifyReadRequest{received});
    if (r.header.status == Status::kOk) {
      each(decoded<link::IdentifyPoint>(r, CommandId::kIdentifyRead).result);
      ++received;
    } else if (r.header.reason == link::Reason::kNotMeasured) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    } else if (r.header.reason == link::Reason::kRunAborted) {
      throw RunAborted("the identification ended at point " + std::to_string(received + 1) +
                       " of " + std::to_string(points) + " (" + link::describe(r) +
                       "): the supervisor ramped the drive to the safe code");
    } else {
      expect_ok(r, CommandId::kIdentifyRead);
    }
  }
  return info.samples / loop_rate_hz;
}

// The linearity plan's points: the leading points of the plan (below the resonance) at which
// the template plant's per-sample step 2π f |G(f)| a2 / fs stays within the first amplitude's
// largest one, which the supervisor's encoder-jump check let pass (section "Plant
// identification", "Linearity check").
unsigned linearity_candidates(const Excitation& e, const PlantGuess& plant,
                              const std::vector<float>& hz) {
  const auto step = [&](float f) {
    return static_cast<double>(f) * std::abs(plant_at(plant, static_cast<double>(f)));
  };
  double fastest = 0.0;
  for (const float f : hz) fastest = std::max(fastest, step(f));
  unsigned n = 0;
  while (n < hz.size() && step(hz[n]) * e.amplitude2_v <= fastest * e.amplitude_v) ++n;
  return n;
}

// The second amplitude over the leading points: the board's own plan check (drive range,
// travel) decides how many it takes; a refused plan moves nothing, so the count shrinks until
// one is accepted (or none, below two points). The supervisor's ramp after the first plan
// (kStillRamping, kNotIdle) is waited out.
std::vector<identify::PointResult> measure_linearity(board::BoardSession& s, const Excitation& e,
                                                     const PlantGuess& plant,
                                                     const PlanFrames& main, BoardMeasurement& m,
                                                     const std::function<bool()>& interrupted) {
  std::vector<identify::PointResult> results;
  int waits = 0;
  for (unsigned n = linearity_candidates(e, plant, main.frequencies_hz); n >= 2; --n) {
    Excitation sub = e;
    sub.points = n;
    sub.f_max_hz = main.frequencies_hz[n - 1];
    sub.amplitude_v = e.amplitude2_v;
    sub.amplitude2_v = 0.0;
    PlanFrames frames = plan_frames(sub, plant);
    frames.frequencies_hz.assign(main.frequencies_hz.begin(), main.frequencies_hz.begin() + n);
    try {
      m.board_time_s += run_plan(
          s, frames, m.loop_rate_hz, [&](const identify::PointResult& r) { results.push_back(r); },
          interrupted);
      return results;
    } catch (const PlanRefused& refused) {
      const bool busy =
          refused.reason == link::Reason::kStillRamping || refused.reason == link::Reason::kNotIdle;
      if (!busy || ++waits > 500) {
        if (refused.reason != link::Reason::kDriveRange &&
            refused.reason != link::Reason::kTravelRange) {
          throw;
        }
        m.linearity_refusal = refused.what();
        continue;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      ++n;  // the same plan again
    }
  }
  return results;
}

}  // namespace

std::string linearity_summary(const Excitation& e, const BoardMeasurement& m) {
  char head[400];
  std::snprintf(head, sizeof head,
                "linearity: %zu of %zu points checked at %g V change |G| by more than %g %% "
                "(and %g sigma) from %g V; the model is valid for %g V about %g V; flagged:",
                m.flagged(), m.linearity.size(), e.amplitude2_v, 100.0 * e.linearity_threshold,
                kLinearitySigmas, e.amplitude_v, e.amplitude_v, e.closed_loop ? 0.0 : e.bias_v);
  std::string text = head;
  for (const LinearityPoint& l : m.linearity) {
    if (!l.flagged) continue;
    char hz[24];
    std::snprintf(hz, sizeof hz, " %.1f Hz", m.data.points[l.point].frequency_hz);
    text += hz;
  }
  if (m.flagged() == 0) text += " none";
  if (m.linearity.empty()) text += " (no linearity plan admitted: " + m.linearity_refusal + ")";
  return text;
}

double linearity_bound(const Excitation& e, double sigma) {
  return std::max(e.linearity_threshold, kLinearitySigmas * sigma);
}

std::size_t BoardMeasurement::flagged() const {
  return static_cast<std::size_t>(
      std::count_if(linearity.begin(), linearity.end(), [](const auto& l) { return l.flagged; }));
}

BoardMeasurement measure_on_board(board::BoardSession& s, const Excitation& e,
                                  const PlantGuess& plant, const PointProgress& progress,
                                  const std::function<bool()>& interrupted) {
  const link::Response hr = s.request(CommandId::kHello);
  expect_ok(hr, CommandId::kHello);
  const auto hello = decoded<link::HelloInfo>(hr, CommandId::kHello);
  BoardMeasurement m;
  m.loop_rate_hz = static_cast<double>(hello.loop_rate_hz);
  Excitation first = e;
  first.amplitude2_v = 0.0;
  const PlanFrames frames = plan_frames(first, plant);
  m.board_time_s = run_plan(
      s, frames, m.loop_rate_hz,
      [&](const identify::PointResult& r) {
        m.data.points.push_back(frf_point(MeasuredPoint{r, std::nullopt}, m.loop_rate_hz));
        if (progress) progress(m.data.points.size() - 1, e.points, m.data.points.back(), 0.0);
      },
      interrupted);
  if (e.amplitude2_v > 0.0) {
    for (const identify::PointResult& r : measure_linearity(s, e, plant, frames, m, interrupted)) {
      FrfPoint& row = m.data.points.at(r.point);
      const FrfPoint second = frf_point(MeasuredPoint{r, std::nullopt}, m.loop_rate_hz);
      row.linearity = std::abs(second.g) / std::abs(row.g) - 1.0;
      const double sigma =
          std::hypot(row.g_sigma / std::abs(row.g), second.g_sigma / std::abs(second.g));
      m.linearity.push_back(
          {r.point, *row.linearity, sigma, std::abs(*row.linearity) > linearity_bound(e, sigma)});
    }
  }
  m.data.comments = comments(e, hello);
  if (e.amplitude2_v > 0.0) m.data.comments.push_back(linearity_summary(e, m));
  return m;
}

}  // namespace nanoservo::identify

#pragma once
// The configure and telemetry requests onto ServoConfig, and the refusal reasons of the
// ServoApp statuses. The board fixes what the host may not change (encoder and DAC scale,
// zero count, latch timing, the loop rate, the safe DAC code): those fields come from the
// running configuration. The safe code is the board's because changing it moves the output:
// Supervisor::configure sets the command to the new safe code at once.
#include <cstdint>

#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/link/messages.hpp"
#include "nanoservo/link/protocol.hpp"

namespace nanoservo::link {

struct FieldCheck {
  bool ok = true;
  std::uint32_t field = 0;  // byte offset of the offending field in the payload
};

// The range checks ServoApp cannot make itself: enum bytes and the watchdog. Everything else
// (finite values, frequencies, travel, ramp) is ServoApp::configure's to refuse.
constexpr FieldCheck check_fields(const ConfigureRequest& c) {
  if (c.waveform > static_cast<std::uint8_t>(reference::Waveform::kTriangle)) {
    return {false, kFieldWaveform};  // a table waveform needs its table: not over the link
  }
  if (c.rest_at_measured_position > 1) return {false, kFieldRestAtMeasured};
  if (c.antiwindup > static_cast<std::uint8_t>(AntiwindupMode::kAdaptive)) {
    return {false, kFieldAntiwindup};
  }
  if (c.injection_shape > static_cast<std::uint8_t>(reference::InjectionShape::kSine)) {
    return {false, kFieldInjectionShape};
  }
  if (c.watchdog_ms > kMaxWatchdogMs) return {false, kFieldWatchdog};
  return {};
}

inline app::ServoConfig apply_request(const ConfigureRequest& c, app::ServoConfig config) {
  reference::ReferenceConfig& r = config.reference;
  r.waveform = static_cast<reference::Waveform>(c.waveform);
  r.turnaround_fraction = c.turnaround_fraction;
  r.amplitude_um = c.amplitude_um;
  r.offset_um = c.offset_um;
  r.rest_um = c.rest_um;
  r.frequency_hz = c.frequency_hz;
  r.phase_rad = c.phase_rad;
  r.ramp_samples = c.ramp_samples;
  config.rest_at_measured_position = c.rest_at_measured_position != 0;
  config.mode = static_cast<AntiwindupMode>(c.antiwindup);
  supervisor::SupervisorConfig& s = config.supervisor;
  s.max_encoder_step_counts = c.max_encoder_step_counts;
  s.travel_min_counts = c.travel_min_counts;
  s.travel_max_counts = c.travel_max_counts;
  s.saturation_threshold = c.saturation_threshold;
  s.arming_samples = c.arming_samples;
  s.fault_ramp_samples = c.fault_ramp_samples;
  reference::InjectionConfig& i = config.injection;
  i.shape = static_cast<reference::InjectionShape>(c.injection_shape);
  i.amplitude_v = c.injection_amplitude_v;
  i.frequency_hz = c.injection_frequency_hz;
  i.width_s = c.injection_width_s;
  i.start_s = c.injection_start_s;
  return config;
}

// The request that reproduces `config` (a host reads the defaults from it, tests round-trip).
inline ConfigureRequest request_from(const app::ServoConfig& config, std::uint32_t watchdog_ms) {
  const reference::ReferenceConfig& r = config.reference;
  const supervisor::SupervisorConfig& s = config.supervisor;
  const reference::InjectionConfig& i = config.injection;
  ConfigureRequest c;
  c.waveform = static_cast<std::uint8_t>(r.waveform);
  c.turnaround_fraction = r.turnaround_fraction;
  c.amplitude_um = r.amplitude_um;
  c.offset_um = r.offset_um;
  c.rest_um = r.rest_um;
  c.frequency_hz = r.frequency_hz;
  c.phase_rad = r.phase_rad;
  c.ramp_samples = r.ramp_samples;
  c.rest_at_measured_position = config.rest_at_measured_position ? 1 : 0;
  c.antiwindup = static_cast<std::uint8_t>(config.mode);
  c.max_encoder_step_counts = s.max_encoder_step_counts;
  c.travel_min_counts = s.travel_min_counts;
  c.travel_max_counts = s.travel_max_counts;
  c.saturation_threshold = s.saturation_threshold;
  c.arming_samples = s.arming_samples;
  c.fault_ramp_samples = s.fault_ramp_samples;
  c.injection_shape = static_cast<std::uint8_t>(i.shape);
  c.injection_amplitude_v = i.amplitude_v;
  c.injection_frequency_hz = i.frequency_hz;
  c.injection_width_s = i.width_s;
  c.injection_start_s = i.start_s;
  c.watchdog_ms = watchdog_ms;
  return c;
}

constexpr Reason reason_for(app::AppStatus status) {
  switch (status) {
    case app::AppStatus::kOk:
      return Reason::kNone;
    case app::AppStatus::kNotIdle:
      return Reason::kNotIdle;
    case app::AppStatus::kBadConversion:
      return Reason::kBadConversion;
    case app::AppStatus::kBadSupervisor:
      return Reason::kBadSupervisor;
    case app::AppStatus::kBadReference:
      return Reason::kBadReference;
    case app::AppStatus::kBlobRejected:
      return Reason::kBlobRejected;
    case app::AppStatus::kFormatMissing:
      return Reason::kFormatMissing;
    case app::AppStatus::kControllerRejected:
      return Reason::kControllerRejected;
    case app::AppStatus::kScalingChanged:
      return Reason::kScalingChanged;
    case app::AppStatus::kBadInjection:
      return Reason::kBadInjection;
    case app::AppStatus::kSampleRateMismatch:
      return Reason::kSampleRateMismatch;
  }
  return Reason::kBadField;
}

}  // namespace nanoservo::link

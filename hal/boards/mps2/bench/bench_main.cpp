// Timing-benchmark image for QEMU mps2 (AN386 Cortex-M4F, AN385 Cortex-M3).
//
// Every measured region is bracketed by calls to bench_begin(id) and bench_end(id), two
// noinline functions whose addresses the host reads from the ELF. `nanoservo bench` runs this
// image with `-singlestep -d exec,nochain`, which logs one line per executed instruction, and
// counts the lines between the two markers. Case 0 is an empty region: its count is the marker
// overhead, subtracted from every other case.
//
// The console lists the cases ("case <id> <format> <mode> <sat|unsat> <u_m bits> ...") and the
// stack and static-RAM figures, so the host can label the counts and check that the saturated
// cases really saturated.
#include <array>
#include <cstdint>
#include <cstring>
#include <utility>

#include "console.hpp"
#include "nanoservo/control/tracking_controller.hpp"
#include "nanoservo/identify/excitation.hpp"
#include "nanoservo/reference/injection_generator.hpp"
#include "nanoservo/testing/bench_controllers.hpp"
#include "nanoservo/testing/bench_harmonic_controllers.hpp"
#include "reference_cascade.hpp"
#include "reference_stage.hpp"

extern "C" {
__attribute__((noinline, used)) void bench_begin(unsigned id) {
  __asm__ volatile("" ::"r"(id) : "memory");
}
__attribute__((noinline, used)) void bench_end(unsigned id) {
  __asm__ volatile("" ::"r"(id) : "memory");
}
}

namespace {

using nanoservo::AntiwindupMode;
using nanoservo::board::print;
using nanoservo::board::print_hex;
using nanoservo::board::print_unsigned;

// The configure() statuses in this file are dropped on purpose (static_cast<void>): a test of
// the status changes the code GCC generates around the measured regions that follow it in the
// same function (a region's count includes the caller's volatile loads and the call), and it
// moved the stage, comparison and injected counts by up to 10 instructions. The configurations
// are constants of this image; target.bench.structure and target.bench.injected_steps check
// that each controller's saturated case saturated, which a controller left unconfigured fails.
// The controllers are built for the layout of the benchmarked design (controller_layout_of), as a
// firmware image built against a generated design header is: every block is unrolled.
nanoservo::TrackingController<nanoservo::F32, nanoservo::controller_layout_of(
                                                  nanoservo::bench::kBenchControllerF32)>
    controller_f32;
nanoservo::TrackingController<nanoservo::Q31, nanoservo::controller_layout_of(
                                                  nanoservo::bench::kBenchControllerQ31)>
    controller_q31;
constexpr unsigned kComparisonSections =
    nanoservo::bench::robust_step_sections(nanoservo::bench::kBenchControllerF32);
nanoservo::bench::Df2tCascadeF32<kComparisonSections> df2t_same_sections;
nanoservo::bench::Df2tCascadeF32<8> df2t_eight_sections;
nanoservo::bench::Df1Cascade32x64Q31<kComparisonSections> df1_same_sections;
nanoservo::bench::Df1Cascade32x64Q31<8> df1_eight_sections;

volatile float input_r_f32;
volatile float input_y_f32;
volatile std::int32_t input_r_q31;
volatile std::int32_t input_y_q31;
volatile float sink_f32;
volatile std::int32_t sink_q31;
volatile float input_d_f32;
volatile std::int32_t input_d_q31;
template <class Sample>
volatile Sample output_sink;

// The step under test as its own function, so its code size is one symbol and its stack
// frame is measured as the ISR would see it.
__attribute__((noinline)) float step_f32(float r, float y) {
  return controller_f32.step(r, y);
}
__attribute__((noinline)) std::int32_t step_q31(std::int32_t r, std::int32_t y) {
  return controller_q31.step(r, y);
}
// The step with a test signal injected ahead of the saturation (step(r, y, d)); d is read from
// a volatile inside the step, as the ISR passes the generator's sample.
__attribute__((noinline)) float step_f32_injected(float r, float y) {
  return controller_f32.step(r, y, input_d_f32);
}
__attribute__((noinline)) std::int32_t step_q31_injected(std::int32_t r, std::int32_t y) {
  return controller_q31.step(r, y, input_d_q31);
}

// Stack use of one call: paint below the current stack pointer, run, find the deepest word
// that changed.
constexpr std::size_t kPaintWords = 512;
constexpr std::uint32_t kPaint = 0xC5AC'CE55U;

template <class Body>
__attribute__((noinline)) std::uint32_t measure_stack(Body body) {
  std::uint32_t* sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  volatile std::uint32_t* const bottom = sp - kPaintWords;
  for (volatile std::uint32_t* w = bottom; w < sp - 16; ++w) *w = kPaint;
  body();
  volatile std::uint32_t* w = bottom;
  while (w < sp - 16 && *w == kPaint) ++w;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(sp) -
                                    reinterpret_cast<std::uintptr_t>(w));
}

const char* mode_name(AntiwindupMode mode) {
  switch (mode) {
    case AntiwindupMode::kNone:
      return "none";
    case AntiwindupMode::kWestonPostlethwaite:
      return "wp";
    case AntiwindupMode::kRobust:
      return "robust";
    case AntiwindupMode::kAdaptive:
      return "adaptive";
  }
  return "?";
}

void print_case(unsigned id, const char* format, const char* mode, const char* saturation,
                std::uint32_t u_m_bits, std::uint32_t u_tilde_bits) {
  print("case ");
  print_unsigned(id);
  print(" ");
  print(format);
  print(" ");
  print(mode);
  print(" ");
  print(saturation);
  print(" ");
  print_hex(u_m_bits);
  print(" ");
  print_hex(u_tilde_bits);
  print("\n");
}

std::uint32_t bits(float v) {
  std::uint32_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

unsigned next_id = 1;

// Drives the controller into the wanted condition before the measured step: a constant error
// (small positive for the unsaturated case, large for the saturated one) until u is strictly
// inside [σ1, σ2] (at least 5% of the range away from both bounds) or beyond σ2, at most 8000
// samples; every state is then non-zero. The measured step uses the same input, and the image
// reports u_m and ũ of that step, so `nanoservo bench` checks the condition held.
// The controller is stepped through the same noinline wrapper as the measured step, so the
// wrapper stays its only caller (a second call site would let -Os outline the step body).
template <class Controller, class Sample>
void drive_into(const Controller& c, Sample (*step)(Sample, Sample), Sample r, Sample y,
                Sample lower, Sample upper, bool saturate, volatile Sample& sink) {
  for (int i = 0; i < 8000; ++i) {
    const auto& s = c.signals();
    if (i > 4 && saturate && s.u > upper) return;
    if (i > 4 && !saturate && s.u_tilde == Sample{} && s.u > lower && s.u < upper) return;
    sink = step(r, y);
  }
}

void run_f32(AntiwindupMode mode, bool saturate) {
  const auto& coefficients = nanoservo::bench::kBenchControllerF32;
  static_cast<void>(controller_f32.configure(coefficients));
  controller_f32.reset();
  controller_f32.set_mode(mode);
  const float margin = 0.05F * (coefficients.sigma2_v - coefficients.sigma1_v);
  input_r_f32 = saturate ? 80.0F : 0.3F;
  input_y_f32 = saturate ? -20.0F : 0.29F;
  drive_into(controller_f32, &step_f32, input_r_f32, input_y_f32, coefficients.sigma1_v + margin,
             coefficients.sigma2_v - (saturate ? -margin : margin), saturate, sink_f32);
  const unsigned id = next_id++;
  bench_begin(id);
  sink_f32 = step_f32(input_r_f32, input_y_f32);
  bench_end(id);
  const auto& s = controller_f32.signals();
  print_case(id, "f32", mode_name(mode), saturate ? "sat" : "unsat", bits(s.u_m), bits(s.u_tilde));
}

void run_q31(AntiwindupMode mode, bool saturate) {
  const auto& coefficients = nanoservo::bench::kBenchControllerQ31;
  static_cast<void>(controller_q31.configure(coefficients));
  controller_q31.reset();
  controller_q31.set_mode(mode);
  // Position full scale 128 µm: 0.3 µm ≈ 5.0e6, 80 µm ≈ 1.34e9.
  input_r_q31 = saturate ? 1342177280 : 5033165;
  input_y_q31 = saturate ? -335544320 : 4865393;
  const float vfs = coefficients.scaling.voltage_full_scale_v;
  const float margin = 0.05F * (coefficients.sigma2_v - coefficients.sigma1_v);
  const auto to_q31 = [vfs](float v) { return static_cast<std::int32_t>(v / vfs * 2147483648.0F); };
  drive_into(controller_q31, &step_q31, input_r_q31, input_y_q31,
             to_q31(coefficients.sigma1_v + margin),
             to_q31(coefficients.sigma2_v - (saturate ? 0.0F : margin)), saturate, sink_q31);
  const unsigned id = next_id++;
  bench_begin(id);
  sink_q31 = step_q31(input_r_q31, input_y_q31);
  bench_end(id);
  const auto& s = controller_q31.signals();
  print_case(id, "q31", mode_name(mode), saturate ? "sat" : "unsat",
             static_cast<std::uint32_t>(s.u_m), static_cast<std::uint32_t>(s.u_tilde));
}

// The robust step with a 0.25 V test signal through step(r, y, d), labelled "robust+d"; copies
// of the two functions above, so their measured regions stay exactly as they were.
void run_f32_injected(bool saturate) {
  const AntiwindupMode mode = AntiwindupMode::kRobust;
  const auto& coefficients = nanoservo::bench::kBenchControllerF32;
  static_cast<void>(controller_f32.configure(coefficients));
  controller_f32.reset();
  controller_f32.set_mode(mode);
  const float margin = 0.05F * (coefficients.sigma2_v - coefficients.sigma1_v);
  input_r_f32 = saturate ? 80.0F : 0.3F;
  input_y_f32 = saturate ? -20.0F : 0.29F;
  input_d_f32 = 0.25F;
  drive_into(controller_f32, &step_f32_injected, input_r_f32, input_y_f32,
             coefficients.sigma1_v + margin, coefficients.sigma2_v - (saturate ? -margin : margin),
             saturate, sink_f32);
  const unsigned id = next_id++;
  bench_begin(id);
  sink_f32 = step_f32_injected(input_r_f32, input_y_f32);
  bench_end(id);
  const auto& s = controller_f32.signals();
  print_case(id, "f32", "robust+d", saturate ? "sat" : "unsat", bits(s.u_m), bits(s.u_tilde));
}

void run_q31_injected(bool saturate) {
  const AntiwindupMode mode = AntiwindupMode::kRobust;
  const auto& coefficients = nanoservo::bench::kBenchControllerQ31;
  static_cast<void>(controller_q31.configure(coefficients));
  controller_q31.reset();
  controller_q31.set_mode(mode);
  // Position full scale 128 µm: 0.3 µm ≈ 5.0e6, 80 µm ≈ 1.34e9.
  input_r_q31 = saturate ? 1342177280 : 5033165;
  input_y_q31 = saturate ? -335544320 : 4865393;
  const float vfs = coefficients.scaling.voltage_full_scale_v;
  const float margin = 0.05F * (coefficients.sigma2_v - coefficients.sigma1_v);
  const auto to_q31 = [vfs](float v) { return static_cast<std::int32_t>(v / vfs * 2147483648.0F); };
  input_d_q31 = to_q31(0.25F);
  drive_into(controller_q31, &step_q31_injected, input_r_q31, input_y_q31,
             to_q31(coefficients.sigma1_v + margin),
             to_q31(coefficients.sigma2_v - (saturate ? 0.0F : margin)), saturate, sink_q31);
  const unsigned id = next_id++;
  bench_begin(id);
  sink_q31 = step_q31_injected(input_r_q31, input_y_q31);
  bench_end(id);
  const auto& s = controller_q31.signals();
  print_case(id, "q31", "robust+d", saturate ? "sat" : "unsat", static_cast<std::uint32_t>(s.u_m),
             static_cast<std::uint32_t>(s.u_tilde));
}

template <class Cascade, class Sample>
void run_cascade(Cascade& cascade, const char* name, Sample small, Sample large) {
  for (auto& k : cascade.c) {
    if constexpr (sizeof(k.b0) == 4 && Sample{1} / 2 == Sample{0}) {
      k = {1 << 28, 1 << 27, 1 << 26, 1 << 29, -(1 << 28)};
    } else {
      k = {0.5F, 0.25F, 0.125F, 1.2F, -0.5F};
    }
  }
  for (const bool saturate : {false, true}) {
    const unsigned id = next_id++;
    volatile Sample in = saturate ? large : small;
    bench_begin(id);
    output_sink<Sample> = cascade.step(in);
    bench_end(id);
    print("case ");
    print_unsigned(id);
    print(" cascade ");
    print(name);
    print(saturate ? " sat " : " unsat ");
    print_unsigned(sizeof(cascade.c) / sizeof(cascade.c[0]));
    print("\n");
  }
}

// Per-stage cost: each block of the robust step as a stand-alone FixedCascade with the same
// coefficients and layout as inside the controller, and one section of each kind alone; the
// same blocks with the reference kernels (reference_stage.hpp) as "ref_". The step minus its
// stages is the glue: signal stores, sums, saturation, dead zone, transfer offset, the nonfinite
// probe, the mode test and the call.
template <class Cascade>
void run_stage_f32(const char* prefix, const char* name,
                   const nanoservo::CascadeCoefficients<nanoservo::SectionF32>& c) {
  static Cascade cascade;
  static_cast<void>(cascade.configure(c));
  for (int i = 0; i < 4; ++i) sink_f32 = cascade.step(0.01F * static_cast<float>(i + 1));
  input_r_f32 = 0.3F;
  const unsigned id = next_id++;
  bench_begin(id);
  sink_f32 = cascade.step(input_r_f32);
  bench_end(id);
  print("case ");
  print_unsigned(id);
  print(" stage ");
  print(prefix);
  print(name);
  print(" ");
  print_unsigned(static_cast<unsigned>(Cascade::section_count()));
  print("\n");
}

// The Q31 counterpart; the stage's saturation count lives beside it, as the controller's does.
template <class Cascade>
void run_stage_q31(const char* prefix, const char* name,
                   const nanoservo::CascadeCoefficients<nanoservo::SectionQ31>& c) {
  static Cascade cascade;
  static std::uint32_t saturations;
  static_cast<void>(cascade.configure(c));
  for (int i = 0; i < 4; ++i) sink_q31 = cascade.step((i + 1) * 1000000, saturations);
  input_r_q31 = 5033165;
  const unsigned id = next_id++;
  bench_begin(id);
  sink_q31 = cascade.step(input_r_q31, saturations);
  bench_end(id);
  print("case ");
  print_unsigned(id);
  print(" stage ");
  print(prefix);
  print(name);
  print(" ");
  print_unsigned(static_cast<unsigned>(Cascade::section_count()));
  print("\n");
}

// One sample of the test-signal generator (the table2 pulse shape, 10 samples of delay), measured
// in the delay, inside a pulse and between pulses: constant time means the three counts agree.
template <class Format>
void run_injection_stage(const char* name) {
  static nanoservo::reference::InjectionGenerator<Format> generator;
  nanoservo::reference::InjectionConfig c;
  c.shape = nanoservo::reference::InjectionShape::kPulse;
  c.amplitude_v = 0.5F;
  c.start_s = 0.0005F;
  c.voltage_full_scale_v = nanoservo::bench::kBenchControllerQ31.scaling.voltage_full_scale_v;
  static_cast<void>(generator.configure(c));
  int sample = 0;
  for (const auto& [at, where] :
       {std::pair{5, "_delay"}, std::pair{20, "_pulse"}, std::pair{200, "_gap"}}) {
    for (; sample < at; ++sample) output_sink<typename Format::Sample> = generator.next();
    const unsigned id = next_id++;
    bench_begin(id);
    output_sink<typename Format::Sample> = generator.next();
    bench_end(id);
    ++sample;
    print("case ");
    print_unsigned(id);
    print(" stage ");
    print(name);
    print(where);
    print(" 0\n");
  }
}

// The injection cases in a function of their own, kept out of main, so adding them left the code
// the compiler generates for the other cases in main (the comparison cascades) unchanged.
__attribute__((noinline)) void run_injection_cases() {
  for (const bool saturate : {false, true}) {
    run_f32_injected(saturate);
    run_q31_injected(saturate);
  }
  run_injection_stage<nanoservo::F32>("injection_pulse_f32");
  run_injection_stage<nanoservo::Q31>("injection_pulse_q31");
}

// The robust step of the multi-mode designs (tools/design/README.md, "Multi-mode internal
// model"), labelled "robust-m<modes>": each design's controllers, step wrappers and drive in a
// template of their own, called from run_harmonic_cases() only, so the cases above keep the
// code GCC generates for them.
template <const nanoservo::ControllerF32& kF32, const nanoservo::ControllerQ31& kQ31>
struct HarmonicStep {
  static inline nanoservo::TrackingController<nanoservo::F32, nanoservo::controller_layout_of(kF32)>
      f32;
  static inline nanoservo::TrackingController<nanoservo::Q31, nanoservo::controller_layout_of(kQ31)>
      q31;
  __attribute__((noinline)) static float step_f32(float r, float y) { return f32.step(r, y); }
  __attribute__((noinline)) static std::int32_t step_q31(std::int32_t r, std::int32_t y) {
    return q31.step(r, y);
  }

  static void run(const char* label, bool saturate) {
    const float margin = 0.05F * (kF32.sigma2_v - kF32.sigma1_v);
    unsigned id = 0;
#if defined(__ARM_FP)
    // float32 on the FPU core only: the Cortex-M3's soft-float step is not a configuration the
    // budget counts, and its drive loop under instruction tracing would double the run.
    static_cast<void>(f32.configure(kF32));
    f32.reset();
    f32.set_mode(AntiwindupMode::kRobust);
    input_r_f32 = saturate ? 80.0F : 0.3F;
    input_y_f32 = saturate ? -20.0F : 0.29F;
    drive_into(f32, &step_f32, input_r_f32, input_y_f32, kF32.sigma1_v + margin,
               kF32.sigma2_v - (saturate ? -margin : margin), saturate, sink_f32);
    id = next_id++;
    bench_begin(id);
    sink_f32 = step_f32(input_r_f32, input_y_f32);
    bench_end(id);
    print_case(id, "f32", label, saturate ? "sat" : "unsat", bits(f32.signals().u_m),
               bits(f32.signals().u_tilde));
#endif
    static_cast<void>(q31.configure(kQ31));
    q31.reset();
    q31.set_mode(AntiwindupMode::kRobust);
    input_r_q31 = saturate ? 1342177280 : 5033165;
    input_y_q31 = saturate ? -335544320 : 4865393;
    const float vfs = kQ31.scaling.voltage_full_scale_v;
    const auto to_q31 = [vfs](float v) {
      return static_cast<std::int32_t>(v / vfs * 2147483648.0F);
    };
    drive_into(q31, &step_q31, input_r_q31, input_y_q31, to_q31(kQ31.sigma1_v + margin),
               to_q31(kQ31.sigma2_v - (saturate ? 0.0F : margin)), saturate, sink_q31);
    id = next_id++;
    bench_begin(id);
    sink_q31 = step_q31(input_r_q31, input_y_q31);
    bench_end(id);
    print_case(id, "q31", label, saturate ? "sat" : "unsat",
               static_cast<std::uint32_t>(q31.signals().u_m),
               static_cast<std::uint32_t>(q31.signals().u_tilde));
  }
};

__attribute__((noinline)) void run_harmonic_cases() {
  for (const bool saturate : {false, true}) {
#if NANOSERVO_BENCH_HARMONIC_TABLES
    namespace g = nanoservo::generated;
    HarmonicStep<g::paper_50hz_harmonic_123::kControllerF32,
                 g::paper_50hz_harmonic_123::kControllerQ31>::run("robust-m3", saturate);
    HarmonicStep<g::paper_50hz_harmonic::kControllerF32,
                 g::paper_50hz_harmonic::kControllerQ31>::run("robust-m5", saturate);
#else
    static_cast<void>(saturate);
#endif
  }
}

// One tick of the identify mode's excitation and lock-in (firmware/identify/excitation.hpp):
// open loop (the drive code from bias + sine) while settling and while integrating (the
// lock-in's six references and eight multiply-accumulates: the most expensive tick), and closed
// loop (the test signal, then the observation of the controller's code) while integrating.
// Constant time per phase of the schedule: the counts of the samples measured in a phase agree.
template <class Format>
void run_identify_stage(const char* open_name, const char* closed_name) {
  static nanoservo::identify::Excitation<Format> excitation;
  nanoservo::identify::Segment segment;
  segment.increment = nanoservo::reference::PhaseAccumulator::increment_for(3.0 / 400.0);
  segment.amplitude_codes_q8 = 31457 * 256;  // 0.3 V of a 20-bit DAC over 10 V
  segment.amplitude_per_unit_v = 0.3F * 0x1p-31F;
  segment.amplitude_q31 = 20132659;  // 0.3 V of a 32 V full scale
  segment.settle_samples = 400;
  segment.block_samples = 400;
  segment.blocks = 8;
  excitation.begin(0);
  excitation.start(segment);
  volatile std::int32_t counts = 36000;
  volatile std::uint32_t code = 314572;
  int sample = 0;
  for (const auto& [at, where] : {std::pair{10, "_settle"}, std::pair{700, "_integrate"}}) {
    for (; sample < at; ++sample) output_sink<std::uint32_t> = excitation.open_loop_code(counts);
    const unsigned id = next_id++;
    bench_begin(id);
    output_sink<std::uint32_t> = excitation.open_loop_code(counts);
    bench_end(id);
    ++sample;
    print("case ");
    print_unsigned(id);
    print(" stage ");
    print(open_name);
    print(where);
    print(" 0\n");
  }
  const unsigned id = next_id++;
  bench_begin(id);
  output_sink<typename Format::Sample> = excitation.injection();
  excitation.observe(code, counts);
  bench_end(id);
  print("case ");
  print_unsigned(id);
  print(" stage ");
  print(closed_name);
  print("_integrate 0\n");
}

// The identify cases in a function of their own, as the injection cases are.
__attribute__((noinline)) void run_identify_cases() {
  run_identify_stage<nanoservo::F32>("identify_open_f32", "identify_closed_f32");
  run_identify_stage<nanoservo::Q31>("identify_open_q31", "identify_closed_q31");
}

constexpr nanoservo::ControllerLayout kLayoutF32 =
    nanoservo::controller_layout_of(nanoservo::bench::kBenchControllerF32);

template <nanoservo::SectionKind kKind>
constexpr nanoservo::numeric::CascadeLayout kOneSection{1, {kKind}};

template <nanoservo::SectionKind kKind>
nanoservo::CascadeCoefficients<nanoservo::SectionF32> one_section(float c0) {
  nanoservo::CascadeCoefficients<nanoservo::SectionF32> c{};
  c.section_count = 1;
  c.sections[0].kind = kKind;
  c.sections[0].c = {0.5F, c0, kKind == nanoservo::SectionKind::kDelta1 ? 1.0e-3F : 0.1F,
                     kKind == nanoservo::SectionKind::kDelta1 ? 0.0F : -0.5F, 0.0F};
  return c;
}

template <nanoservo::SectionKind kKind>
nanoservo::CascadeCoefficients<nanoservo::SectionQ31> one_section_q31(float c0) {
  const auto f = one_section<kKind>(c0);
  nanoservo::numeric::SectionDouble d{kKind, {}};
  for (std::size_t i = 0; i < d.c.size(); ++i) d.c[i] = static_cast<double>(f.sections[0].c[i]);
  nanoservo::CascadeCoefficients<nanoservo::SectionQ31> c{};
  c.section_count = 1;
  static_cast<void>(nanoservo::numeric::quantize(d, c.sections[0]));
  return c;
}

// Every block of the step and one section of each kind, with the kernels the firmware runs
// (Fixed) and with the reference kernels (Reference).
template <class Section, template <nanoservo::numeric::CascadeLayout> class Fixed,
          template <nanoservo::numeric::CascadeLayout> class Reference,
          nanoservo::ControllerLayout kLayout, class Run>
void run_blocks(const nanoservo::ControllerCoefficients<Section>& c, const char* prefix,
                const char* reference_prefix, Run run) {
  using nanoservo::SectionKind;
  run.template operator()<Fixed<kLayout.k>>(prefix, "k", c.k);
  run.template operator()<Fixed<kLayout.internal_model>>(prefix, "internal_model",
                                                         c.internal_model);
  run.template operator()<Fixed<kLayout.theta1>>(prefix, "theta1", c.theta1);
  run.template operator()<Fixed<kLayout.theta2>>(prefix, "theta2", c.theta2);
  run.template operator()<Fixed<kLayout.theta2_wp>>(prefix, "theta2_wp", c.theta2_wp);
  run.template operator()<Reference<kLayout.k>>(reference_prefix, "k", c.k);
  run.template operator()<Reference<kLayout.internal_model>>(reference_prefix, "internal_model",
                                                             c.internal_model);
  run.template operator()<Reference<kLayout.theta1>>(reference_prefix, "theta1", c.theta1);
  run.template operator()<Reference<kLayout.theta2>>(reference_prefix, "theta2", c.theta2);
  run.template operator()<Reference<kLayout.theta2_wp>>(reference_prefix, "theta2_wp", c.theta2_wp);
}

template <class Section, template <nanoservo::numeric::CascadeLayout> class Fixed,
          template <nanoservo::numeric::CascadeLayout> class Reference, class Run, class Make>
void run_sections(const char* prefix, const char* reference_prefix, Run run, Make make) {
  using nanoservo::SectionKind;
  constexpr auto kB = kOneSection<SectionKind::kBiquad>;
  constexpr auto kD1 = kOneSection<SectionKind::kDelta1>;
  constexpr auto kD2 = kOneSection<SectionKind::kDelta2>;
  const auto biquad = make.template operator()<SectionKind::kBiquad>(0.25F);
  const auto delta1 = make.template operator()<SectionKind::kDelta1>(1.0e-3F);
  const auto delta2 = make.template operator()<SectionKind::kDelta2>(1.0e-3F);
  run.template operator()<Fixed<kB>>(prefix, "section_biquad", biquad);
  run.template operator()<Fixed<kD1>>(prefix, "section_delta1", delta1);
  run.template operator()<Fixed<kD2>>(prefix, "section_delta2", delta2);
  run.template operator()<Reference<kB>>(reference_prefix, "section_biquad", biquad);
  run.template operator()<Reference<kD1>>(reference_prefix, "section_delta1", delta1);
  run.template operator()<Reference<kD2>>(reference_prefix, "section_delta2", delta2);
  // Three copies of the biquad: minus one biquad alone, the cost of two more sections in an
  // unrolled cascade (`nanoservo bench`'s per-section figure, free of the stage's fixed cost).
  constexpr nanoservo::numeric::CascadeLayout kB3{
      3, {SectionKind::kBiquad, SectionKind::kBiquad, SectionKind::kBiquad}};
  auto three = biquad;
  three.section_count = 3;
  three.sections[1] = three.sections[2] = biquad.sections[0];
  run.template operator()<Fixed<kB3>>(prefix, "three_biquads", three);
  run.template operator()<Reference<kB3>>(reference_prefix, "three_biquads", three);
}

template <nanoservo::numeric::CascadeLayout kLayout>
using FixedF32 = nanoservo::numeric::FixedCascade<nanoservo::F32, kLayout>;
template <nanoservo::numeric::CascadeLayout kLayout>
using FixedQ31 = nanoservo::numeric::FixedCascade<nanoservo::Q31, kLayout>;

constexpr auto kRunF32 = []<class Cascade>(const char* prefix, const char* name, const auto& c) {
  run_stage_f32<Cascade>(prefix, name, c);
};
constexpr auto kRunQ31 = []<class Cascade>(const char* prefix, const char* name, const auto& c) {
  run_stage_q31<Cascade>(prefix, name, c);
};
constexpr auto kMakeF32 = []<nanoservo::SectionKind kKind>(float c0) {
  return one_section<kKind>(c0);
};
constexpr auto kMakeQ31 = []<nanoservo::SectionKind kKind>(float c0) {
  return one_section_q31<kKind>(c0);
};

void run_stages() {
  using nanoservo::SectionF32;
  using nanoservo::SectionQ31;
  using nanoservo::bench::ReferenceStageF32;
  using nanoservo::bench::ReferenceStageQ31;
  constexpr nanoservo::ControllerLayout kLayoutQ31 =
      nanoservo::controller_layout_of(nanoservo::bench::kBenchControllerQ31);
  run_blocks<SectionF32, FixedF32, ReferenceStageF32, kLayoutF32>(
      nanoservo::bench::kBenchControllerF32, "f32_", "f32_ref_", kRunF32);
  run_sections<SectionF32, FixedF32, ReferenceStageF32>("f32_", "f32_ref_", kRunF32, kMakeF32);
  run_blocks<SectionQ31, FixedQ31, ReferenceStageQ31, kLayoutQ31>(
      nanoservo::bench::kBenchControllerQ31, "q31_", "q31_ref_", kRunQ31);
  run_sections<SectionQ31, FixedQ31, ReferenceStageQ31>("q31_", "q31_ref_", kRunQ31, kMakeQ31);
}

}  // namespace

int main() {
  print("bench ");
  print(nanoservo::bench::kBenchControllerName);
  print("\n");
  bench_begin(0);
  bench_end(0);
  print("case 0 calibration\n");

  for (const AntiwindupMode mode : {AntiwindupMode::kNone, AntiwindupMode::kWestonPostlethwaite,
                                    AntiwindupMode::kRobust, AntiwindupMode::kAdaptive}) {
    run_f32(mode, false);
    run_f32(mode, true);
    run_q31(mode, false);
    run_q31(mode, true);
  }
  run_injection_cases();
  run_harmonic_cases();
  run_cascade(df2t_same_sections, "df2t_f32", 0.001F, 1.0e30F);
  run_cascade(df2t_eight_sections, "df2t_f32", 0.001F, 1.0e30F);
  run_cascade(df1_same_sections, "df1_32x64_q31", std::int32_t{1000}, std::int32_t{2147483647});
  run_cascade(df1_eight_sections, "df1_32x64_q31", std::int32_t{1000}, std::int32_t{2147483647});
  run_stages();
  run_identify_cases();

  // Stack of one robust step, and the controllers' static storage.
  static_cast<void>(controller_f32.configure(nanoservo::bench::kBenchControllerF32));
  controller_f32.set_mode(AntiwindupMode::kRobust);
  static_cast<void>(controller_q31.configure(nanoservo::bench::kBenchControllerQ31));
  controller_q31.set_mode(AntiwindupMode::kRobust);
  print("stack f32 ");
  print_unsigned(measure_stack([] { sink_f32 = step_f32(input_r_f32, input_y_f32); }));
  print("\nstack q31 ");
  print_unsigned(measure_stack([] { sink_q31 = step_q31(input_r_q31, input_y_q31); }));
  print("\nstatic f32 ");
  print_unsigned(sizeof(controller_f32));
  print("\nstatic q31 ");
  print_unsigned(sizeof(controller_q31));
  print("\ncomparison_sections ");
  print_unsigned(kComparisonSections);
  print("\nend\n");
  return 0;
}

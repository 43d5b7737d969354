#pragma once
// The physical model of the piezo nanostage behind the identified transfer function (31):
//
//   G(s) = x_o(s) / u(s) = b0 / (s^3 + a2 s^2 + a1 s + a0)      [m/V]
//   identified: a2 = 5810, a1 = 1.09e7, a0 = 3.52e10, b0 = 5.13e5
//
// Structure (Fig. 8): an electrical part (voltage amplifier driving the piezo capacitance
// through its output resistance: one real pole) followed by the mechanical part (platform
// mass, flexure stiffness, damping: one second-order mode), both referred to the platform:
//
//   electrical   dv_p/dt = p_e (v - h - v_p)                v_p: piezo voltage, unity DC gain
//   mechanical   m x'' + c x' + k x = kappa v_p             kappa: force per volt at the platform
//
// h = H(q) is the hysteresis (bouc_wen.hpp), zero for the linear model: (31)'s b1 H(q) enters
// with the drive, b1 = b0 H / k_amp, so G below is the stage with H = 0.
//
//   G(s) = p_e kappa / ((s + p_e)(m s^2 + c s + k))
//   a2 = p_e + c/m,   a1 = k/m + p_e c/m,   a0 = p_e k/m,   b0 = p_e kappa/m.
//
// The printed coefficient formulas of (31) also carry the electromechanical back-coupling
// (the T_pe^2 terms). It only moves the pole locations, which the identification measured
// directly, so the split below takes the identified poles as they are and refers the coupling
// into them (a cascade with the same G(s)).
//
// The documented split (test StagePhysics.DocumentedSplit; tools/design/README.md, "Loop shape and
// robustness"): the identified cubic factors exactly into
//   p_e   = 5033.79 rad/s (801.2 Hz)          electrical pole
//   wn    = 2644.38 rad/s (420.87 Hz), zeta = 0.14677   mechanical mode
// The stiffness at the platform is the stack stiffness through the bridge: a displacement
// amplification ratio n divides the stiffness by n^2, so k = 80 N/um / 4.8^2 = 3.472 N/um.
// Then m = k / wn^2 = 0.4965 kg effective mass, c = 2 zeta wn m = 385.4 N s/m, and
// kappa = k b0 / a0 = 50.60 N/V. A load on the platform adds to m: 200 g gives a resonance
// scale of sqrt(m / (m + 0.2)) = 0.844.
//
// Header-only, no Eigen, constexpr: the design tools, the simulator and the tests share it.

namespace nanoservo::stage {

// Monic third-order transfer function b0 / (s^3 + a2 s^2 + a1 s + a0), SI units (m/V).
struct StageCoefficients {
  double a2 = 0.0;
  double a1 = 0.0;
  double a0 = 0.0;
  double b0 = 0.0;
};

inline constexpr StageCoefficients kIdentifiedStage{5810.0, 1.09e7, 3.52e10, 5.13e5};

inline constexpr double kStackStiffnessNPerM = 80.0e6;  // Noliac stack, 80 N/um (Sec. III-A)
inline constexpr double kBridgeAmplification = 4.8;     // bridge displacement amplification
inline constexpr double kPlatformStiffnessNPerM =
    kStackStiffnessNPerM / (kBridgeAmplification * kBridgeAmplification);

struct StagePhysics {
  double electrical_pole_rad_s = 0.0;   // p_e
  double stiffness_n_per_m = 0.0;       // k, at the platform
  double mass_kg = 0.0;                 // m, effective moving mass at the platform
  double damping_n_s_per_m = 0.0;       // c
  double force_per_volt_n_per_v = 0.0;  // kappa

  [[nodiscard]] constexpr double static_gain_m_per_v() const {
    return force_per_volt_n_per_v / stiffness_n_per_m;
  }
  [[nodiscard]] constexpr double natural_frequency_squared() const {
    return stiffness_n_per_m / mass_kg;
  }
};

namespace detail {
// The real root of the cubic. Newton from the left of every root converges monotonically for a
// cubic whose other two roots are complex; 60 iterations reach double precision from any
// start between -a2 and 0, so no libm is needed and it stays constexpr.
constexpr double real_pole_magnitude(const StageCoefficients& g) {
  double s = -g.a2;
  for (int i = 0; i < 60; ++i) {
    const double f = ((s + g.a2) * s + g.a1) * s + g.a0;
    const double df = (3.0 * s + 2.0 * g.a2) * s + g.a1;
    s -= f / df;
  }
  return -s;
}
}  // namespace detail

// The split of the identified model at a given platform stiffness (default: 80 N/um, 4.8x).
constexpr StagePhysics physics_from_coefficients(
    const StageCoefficients& g, double platform_stiffness_n_per_m = kPlatformStiffnessNPerM) {
  const double pe = detail::real_pole_magnitude(g);
  const double wn2 = g.a0 / pe;  // (s + pe)(s^2 + (a2 - pe) s + a0/pe)
  const double two_zeta_wn = g.a2 - pe;
  StagePhysics p{};
  p.electrical_pole_rad_s = pe;
  p.stiffness_n_per_m = platform_stiffness_n_per_m;
  p.mass_kg = platform_stiffness_n_per_m / wn2;
  p.damping_n_s_per_m = two_zeta_wn * p.mass_kg;
  p.force_per_volt_n_per_v = platform_stiffness_n_per_m * g.b0 / g.a0;
  return p;
}

inline constexpr StagePhysics kIdentifiedPhysics = physics_from_coefficients(kIdentifiedStage);

constexpr StageCoefficients coefficients(const StagePhysics& p) {
  const double pe = p.electrical_pole_rad_s;
  StageCoefficients g{};
  g.a2 = pe + p.damping_n_s_per_m / p.mass_kg;
  g.a1 = p.stiffness_n_per_m / p.mass_kg + pe * p.damping_n_s_per_m / p.mass_kg;
  g.a0 = pe * p.stiffness_n_per_m / p.mass_kg;
  g.b0 = pe * p.force_per_volt_n_per_v / p.mass_kg;
  return g;
}

// A load mass rigidly attached to the platform (Fig. 19): stiffness, damping coefficient,
// force constant and electrical pole stay; the mode drops as sqrt(m / (m + load)) and its
// damping ratio drops with it.
constexpr StagePhysics with_load(StagePhysics p, double load_kg) {
  p.mass_kg += load_kg;
  return p;
}

constexpr StageCoefficients coefficients_with_load(double load_kg,
                                                   const StagePhysics& p = kIdentifiedPhysics) {
  return coefficients(with_load(p, load_kg));
}

// A model-parameter variation (Fig. 14): the true stage's resonance is resonance_scale times
// the model's and its damping ratio damping_factor times the model's, with the static gain and
// the electrical pole unchanged. Realized physically as a change of the effective mass
// (m / r^2) and of the damping coefficient (c f / r), which keeps k and kappa.
constexpr StagePhysics with_variation(StagePhysics p, double resonance_scale,
                                      double damping_factor) {
  p.mass_kg /= resonance_scale * resonance_scale;
  p.damping_n_s_per_m *= damping_factor / resonance_scale;
  return p;
}

constexpr StageCoefficients coefficients_with_variation(
    double resonance_scale, double damping_factor, const StagePhysics& p = kIdentifiedPhysics) {
  return coefficients(with_variation(p, resonance_scale, damping_factor));
}

// Continuous state space of the cascade, states {v_p [V], x [m], x' [m/s]}, input v [V],
// output x [m]. Row-major 3x3.
struct StageStateSpace {
  double a[3][3] = {};
  double b[3] = {};
  double c[3] = {};
};

constexpr StageStateSpace state_space(const StagePhysics& p) {
  StageStateSpace s{};
  const double pe = p.electrical_pole_rad_s;
  s.a[0][0] = -pe;
  s.b[0] = pe;
  s.a[1][2] = 1.0;
  s.a[2][0] = p.force_per_volt_n_per_v / p.mass_kg;
  s.a[2][1] = -p.stiffness_n_per_m / p.mass_kg;
  s.a[2][2] = -p.damping_n_s_per_m / p.mass_kg;
  s.c[1] = 1.0;
  return s;
}

}  // namespace nanoservo::stage

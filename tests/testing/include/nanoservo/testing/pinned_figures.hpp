#pragma once
// The figures README.md and sim/README.md quote, as this tree computes them, in one place. The
// tests named Pinned.* (sim_tests, design_model_test) and the two Fig. 17 tests of
// tests/sim/tracking_targets_test.cpp hold each figure to kRelative; a figure that is 0 in
// exact arithmetic is held below a bound derived from the numerics instead, and an exact grid
// value exactly. These are regression pins, not targets: the acceptance bounds (the tracking
// targets, the loop-shape bounds) stay in the tests named beside each figure, and those let a
// 10 % regression pass.
//
// Moving a figure is a deliberate act. When a change is meant to move one, run
//   build/host/bin/sim_tests --gtest_filter='Pinned.*:Fig17.*'
//   build/host/bin/design_model_test --gtest_filter='Pinned.*'
// Every test prints its measured figures as a "pinned kName = {...};" line in this file's
// syntax. Copy those lines here, update the README tables that quote them, and say in the
// commit message why they moved.

namespace nanoservo::pinned {

// The runs are deterministic (the sensor noise is seeded), so whatever moves a figure is a
// change of the code. 1 % is far above the six-digit rounding of the values here and below any
// move worth a README update.
inline constexpr double kRelative = 0.01;

// ---------------------------------------------------------------------------------------------
// Simulator (sim/README.md, the targets table of the shipped (31) stage, and "Fig. 12"):
// e_m and L2[e] in nm, sat[u]_m in V, over the scenario's window, robust AW unless named.
// sat[u]_m = 0 means no sample left [σ1, σ2], and is held exactly.

struct Indices {
  double e_m_nm;
  double l2_nm;
  double sat_u_m_v;
};

struct BothFormats {
  Indices f32;
  Indices q31;
};

// Fig. 12, linear stage, ideal sensor. Acceptance: e_m <= 5 nm,
// TrackingTargets.Fig12At50HzWithoutHysteresis, Fig12At5HzWithoutHysteresis.
inline constexpr BothFormats kFig12At50Hz = {{0.0918417, 0.0206528, 0}, {0.0784996, 0.0203056, 0}};
inline constexpr BothFormats kFig12At5Hz = {{0.104056, 0.0262934, 0}, {0.0950804, 0.0266537, 0}};

// Table I, paper stage. Acceptance: 50 Hz e_m <= 450 nm, L2 <= 160 nm; 5 Hz e_m <= 60 nm,
// L2 <= 30 nm (TrackingTargets.TableOneAt50HzRobust, TableOneAt5HzRobust).
inline constexpr BothFormats kTableOneAt50Hz = {{289.696, 121.989, 0}, {289.547, 121.958, 0}};
inline constexpr BothFormats kTableOneAt5Hz = {{26.0242, 2.18015, 0.0053968},
                                               {17.784, 1.98105, 0.00551333}};

// Table II, the main job (tools/run-main.sh prints the f32 robust run), σ2 = 6.75 V.
// Acceptance: e_m <= 1600 nm, L2 <= 400 nm, sat[u]_m <= 0.08 V, robust not worse than W-P by
// more than 10 % (TrackingTargets.TableTwoRobustMeetsBoundsAndIsNotWorseThanWp).
inline constexpr BothFormats kTableTwoRobust = {{1488.04, 372.47, 0.0720763},
                                                {1488.06, 372.422, 0.0705848}};
inline constexpr BothFormats kTableTwoWestonPostlethwaite = {{1464.79, 366.675, 0.0835314},
                                                             {1465.06, 366.679, 0.0826563}};
// table2-saturation-optimized: the same loop with paper_50hz_optimized's θ̃1
// (tools/design/README.md, "Optimized antiwindup"). Acceptance: the scenario's bounds as above;
// against W-P the target of 0.9× is missed on e_m for the reason that section measures
// (TrackingTargets.TableTwoOptimizedBeatsWpOnL2AndSatButNotOnEm).
inline constexpr BothFormats kTableTwoOptimized = {{1467.05, 344.465, 0.0722618},
                                                   {1466.18, 344.458, 0.0735967}};

// The optimized antiwindup's carry-over (README.md, "Design files"; report.md, "Optimized
// antiwindup beside Prop. 1 and W-P"): the three schemes at conditions the cost was not built
// from. Figures only, no acceptance bound (tools/design/README.md, "Optimized antiwindup").
struct AwComparison {
  BothFormats optimized;
  BothFormats prop1;
  BothFormats wp;
};
inline constexpr AwComparison kAwInterference = {
    {{3875.81, 494.72, 0.0735917}, {3875.32, 494.722, 0.0723783}},
    {{4049.34, 506.955, 0.0711274}, {4052.7, 506.989, 0.0713093}},
    {{3928.35, 515.395, 0.083837}, {3927.78, 515.379, 0.0836212}}};
inline constexpr AwComparison kAwSigma2At6p6 = {
    {{4939.7, 1168.37, 0.199286}, {4939.81, 1168.45, 0.200459}},
    {{4937.72, 1341.55, 0.174796}, {4938.51, 1341.59, 0.170977}},
    {{4939.38, 1207.5, 0.254722}, {4939.92, 1207.57, 0.255185}}};
inline constexpr AwComparison kAwStress = {
    {{1765.33, 452.713, 0.0751481}, {1766.64, 452.742, 0.0797169}},
    {{1771.83, 470.484, 0.0730481}, {1772.37, 470.581, 0.072012}},
    {{1765.24, 475.337, 0.0892572}, {1767.64, 475.299, 0.088543}}};

// The raster scenarios' scan indices, paper stage (sim/README.md, "Triangle and raster
// references"): {scan e_m, scan L2[e], sat[u]_m} over the central 80 % of each scan line, with
// the single internal model at the scan frequency, and (Harmonic) the same loops with the
// internal model at f and its odd harmonics to 9f. The scan e_m bound of raster-10hz, 40 nm, is
// met by raster-10hz-harmonic and missed by the single model (sim/README.md, "Known
// shortfalls"; RasterFloor.*).
inline constexpr BothFormats kRaster10HzScan = {{132.637, 48.8106, 0}, {138.283, 48.8804, 0}};
inline constexpr BothFormats kRaster25HzScan = {{454.773, 171.371, 0}, {454.241, 171.417, 0}};
inline constexpr BothFormats kRaster10HzHarmonicScan = {{24.8539, 7.09489, 0},
                                                        {24.3425, 6.95364, 0}};
inline constexpr BothFormats kRaster25HzHarmonicScan = {{93.0744, 38.9815, 0},
                                                        {93.5938, 38.9913, 0}};
inline constexpr BothFormats kRaster50HzHarmonicScan = {{214.42, 116.097, 0}, {214.524, 116.1, 0}};
inline constexpr BothFormats kRaster50HzScan = {{1664.72, 525.827, 0}, {1664.72, 525.81, 0}};
// The adaptive internal-model mode (tools/design/README.md, "Adaptive internal-model control"),
// paper stage: Tables I and II, and the model gain ĝ each run ends at (f32, q31). Acceptance:
// AdaptiveModel.* (convergence to the linear stage's gain, bounded estimate).
inline constexpr BothFormats kTableOneAt50HzAdaptive = {{292.2, 122.0, 0}, {292.4, 122.0, 0}};
inline constexpr BothFormats kTableOneAt5HzAdaptive = {{20.31, 2.32, 0.0063},
                                                       {15.54, 2.06, 0.0065}};
inline constexpr BothFormats kTableTwoAdaptive = {{1460.8, 366.1, 0.0831}, {1460.8, 366.1, 0.0820}};
struct ModelGains {
  double f32;
  double q31;
};
inline constexpr ModelGains kModelGainTableOneAt50Hz = {0.994331, 0.994334};
inline constexpr ModelGains kModelGainTableTwo = {0.993696, 0.993697};

// Fig. 17: table2-saturation without antiwindup (sim/README.md, "Fig. 17"). The paper shows a
// divergence; float32 settles into a bounded orbit instead (Fig17.*: not diverged, no fault,
// e_m below the runner's 20 um limit), and Q31 stops on the supervisor's range check at the
// first clipped crest. The stop time is a sample instant, held to half a sample.
inline constexpr Indices kFig17WithoutAntiwindupF32 = {4112.18, 1186.85, 0.30911};
inline constexpr const char* kFig17WithoutAntiwindupQ31Fault = "Q31 accumulator saturation";
inline constexpr double kFig17WithoutAntiwindupQ31FaultS = 0.27165;

// The plant's frequency response with hysteresis off against the ZOH of G(s), up to 5 kHz
// (sim/README.md, "Linear part"; acceptance 0.05 dB and 0.5 deg,
// PlantFrequencyResponse.MatchesZohOfIdentifiedModelUpTo5kHz). Both errors are 0 in exact
// arithmetic and measure 1.1e-12 dB and 4.7e-12 deg: the rounding of 8000 double steps and a
// least-squares fit, about 1e-13 relative. 1e-9 dB is 1.2e-10 relative (1.2e-10 rad, 6.6e-9
// deg in phase): a thousand times the measured error, and five times below the 4.75e-9 dB the
// unscaled matrix exponentials gave (six digits lost), which must fail.
inline constexpr double kPlantResponseMaxDb = 1e-9;
inline constexpr double kPlantResponseMaxDeg = 1e-8;

// ---------------------------------------------------------------------------------------------
// Designs (README.md, "Design files"; design.json closed_loop, loop_shape and robustness):
// the discrete loop with the ZOH plant and the one-sample delay. The stable load limit and the
// resonance range are points of the design's robustness grid and are held to the grid value.
// Acceptance: Pipeline.Paper50HzShipsAVerifiedDesign and the other Pipeline.* tests (slowest
// mode <= -50 rad/s, ||S||inf <= 2.2, |S(2f)| <= 0.12, |S(3f)| <= 0.26 for the paper weights).

struct LoopFigures {
  const char* design_file;  // in tools/designs
  double slowest_mode_rad_s;
  double max_sensitivity;  // ||S||inf
  double s_at_2f;
  double s_at_3f;
  double max_stable_load_g;
  double resonance_scale_min;
  double resonance_scale_max;
};

inline constexpr LoopFigures kPaper50Hz = {"paper-50hz.toml", -79.3301, 1.7374, 0.101427,
                                           0.209465,          110,      0.9,    1.2};
inline constexpr LoopFigures kPaper5Hz = {"paper-5hz.toml", -158.889, 2.06596, 6.79378e-05,
                                          0.000403583,      80,       0.93,    1.2};
inline constexpr LoopFigures kPaper50HzRobust = {
    "paper-50hz-robust.toml", -79.1997, 1.6793, 0.212352, 0.478911, 200, 0.8, 1.2};
inline constexpr LoopFigures kPaper5HzRobust = {
    "paper-5hz-robust.toml", -158.711, 1.72652, 0.000133784, 0.000794704, 200, 0.8, 1.2};

// The multi-mode internal models, {1, 3, 5, 7, 9} at 50 Hz and {1, 3} at 5 Hz
// (tools/design/README.md, "Multi-mode internal model").
// |S(3f)| is 0 in exact arithmetic and is held below a bound instead (HarmonicDesign.*), so
// expect_pinned's |S(3f)| entry is not used for these two.
inline constexpr LoopFigures kPaper50HzHarmonic = {
    "paper-50hz-harmonic.toml", -79.7529, 3.30295, 0.125397, 0, 45, 0.96, 1.2};
inline constexpr LoopFigures kPaper5HzHarmonic = {
    "paper-5hz-harmonic.toml", -100, 2.29128, 1.7368e-05, 0, 70, 0.94, 1.2};

// Lower gain margin (design.json closed_loop.lower_gain_margin_db, _hz): the gain reduction at
// which the conditionally stable loop loses stability, dB and Hz.
struct LowerMargin {
  const char* design_file;
  double db;
  double hz;
};
inline constexpr LowerMargin kPaper50HzLowerMargin = {"paper-50hz.toml", -22.7112, 76.7368};
inline constexpr LowerMargin kPaper50HzHarmonicLowerMargin = {"paper-50hz-harmonic.toml", -5.61104,
                                                              360.858};
inline constexpr LowerMargin kPaper5HzHarmonicLowerMargin = {"paper-5hz-harmonic.toml", -12.846,
                                                             157.964};

// Table I with the multi-mode internal model, paper stage, robust AW, noise seed 1. Acceptance:
// 5 Hz e_m <= 60 nm, L2 <= 30 nm and no index above table1-5hz's beyond the spread over noise
// seeds; 50 Hz e_m <= 100 nm and L2 <= 50 nm (HarmonicTargets.*).
inline constexpr BothFormats kTableOneAt50HzHarmonic = {{13.1219, 5.57054, 0},
                                                        {14.3985, 5.58019, 0}};
inline constexpr BothFormats kTableOneAt5HzHarmonic = {{19.3336, 1.94828, 0.0077285},
                                                       {20.2284, 2.07918, 0.00367132}};

}  // namespace nanoservo::pinned

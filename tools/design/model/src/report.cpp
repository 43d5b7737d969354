#include "nanoservo/design/model/report.hpp"

#include <cmath>

#include "nanoservo/design/realize/codegen.hpp"
#include "nanoservo/design/realize/section_math.hpp"
#include "nanoservo/plot/plot.hpp"

namespace nanoservo::design::model {

using nlohmann::json;
using realize::json_number;

namespace {

json complex_list(const std::vector<lti::Complex>& values) {
  json out = json::array();
  for (const auto& v : values) out.push_back({json_number(v.real()), json_number(v.imag())});
  return out;
}

json numbers(const std::vector<double>& values) {
  json out = json::array();
  for (double v : values) out.push_back(json_number(v));
  return out;
}

json zpk_json(const Zpk& h) {
  return {{"gain", json_number(h.gain)},
          {"zeros", complex_list(h.zeros)},
          {"poles", complex_list(h.poles)},
          {"sample_time_s", json_number(h.sample_time)}};
}

json event_json(const EventResponse& e) {
  return {{"error_peak_m_per_v", json_number(e.error_peak)},
          {"error_rms_m_per_v", json_number(e.error_rms)},
          {"dead_zone_peak", json_number(e.dead_zone_peak)}};
}

// [antiwindup] method = "optimized": the θ̃1 found, its certificate and the cost J of it, of
// Prop. 1's θ̃1 and of W-P (J = 1), per saturation event (tools/design/README.md, "Optimized
// antiwindup").
json optimized_json(const OptimizedAntiwindup& o, const AntiwindupDesign& aw) {
  json events = json::array();
  for (std::size_t i = 0; i < o.events.size(); ++i) {
    events.push_back({{"event", o.events[i].label},
                      {"optimized", event_json(o.cost.events[i])},
                      {"prop1", event_json(o.prop1_cost.events[i])},
                      {"wp", event_json(o.wp[i])}});
  }
  const Theta1Parameters& p = o.parameters;
  return {{"form", "(gamma0 + g s/omega)/(1 + 2 zeta s/omega + s^2/omega^2)"},
          {"gamma0", json_number(p.gamma0)},
          {"mid_gain", json_number(p.mid_gain)},
          {"omega_rad_s", json_number(p.omega_rad_s)},
          {"zeta", json_number(p.zeta)},
          {"theta1_tilde_s",
           {{"numerator", numbers(aw.theta1_tilde.numerator().descending())},
            {"denominator", numbers(aw.theta1_tilde.denominator().descending())}}},
          {"cost", json_number(o.cost.total)},
          {"prop1_cost", json_number(o.prop1_cost.total)},
          {"wp_cost", 1.0},
          {"f", json_number(o.f)},
          {"prop1_f", json_number(o.prop1_f)},
          {"certificate",
           {{"popov_multiplier_s", json_number(aw.popov.multiplier_s)},
            {"popov_min_margin", json_number(aw.popov.min_margin)},
            {"margin_floor", json_number(kPopovMarginFloor)},
            {"discrete_circle_margin", json_number(o.discrete_circle_margin)}}},
          {"search",
           {{"method", "Nelder-Mead from fixed start points"},
            {"starts", o.starts},
            {"iterations_per_start", o.iterations_per_start},
            {"evaluations", o.evaluations}}},
          {"events", events}};
}

// What design_json's antiwindup is compared with: the paper's printed θ, and with
// method = "optimized" the search's figures and Prop. 1's θ̃1 beside them (the keys gamma, beta,
// f_min stay Prop. 1's; theta1_s and theta2_s are the shipped filters).
void add_antiwindup_comparisons(const DesignResult& r, json& aw) {
  if (r.printed_theta.present) {
    aw["printed_theta_max_rel_difference"] = json_number(r.printed_theta.max_relative_difference);
  }
  if (!r.optimized_antiwindup) return;
  const AntiwindupDesign& p = *r.prop1_antiwindup;
  aw["method"] = "optimized";
  aw["optimized"] = optimized_json(*r.optimized_antiwindup, r.antiwindup);
  aw["prop1"] = {{"gamma", json_number(p.gamma)},
                 {"beta", json_number(p.beta_s)},
                 {"f_min", json_number(p.f_min)},
                 {"popov_min_margin", json_number(p.popov.min_margin)}};
}

json loop_json(const LoopFigures& f) {
  json poles = json::array();
  for (const auto& z : f.poles_z) poles.push_back({json_number(z.real()), json_number(z.imag())});
  return {{"stable", f.stable},
          {"slowest_pole_real_rad_s", json_number(f.slowest_pole_real_rad_s)},
          {"slowest_time_constant_s", json_number(f.slowest_time_constant_s)},
          {"max_sensitivity", json_number(f.max_sensitivity)},
          {"max_sensitivity_hz", json_number(f.max_sensitivity_hz)},
          {"max_complementary_sensitivity", json_number(f.max_complementary)},
          {"bandwidth_hz", json_number(f.bandwidth_hz)},
          {"gain_margin_db", json_number(f.gain_margin_db)},
          {"gain_margin_hz", json_number(f.gain_margin_hz)},
          {"phase_margin_deg", json_number(f.phase_margin_deg)},
          {"phase_margin_hz", json_number(f.phase_margin_hz)},
          {"max_pole_radius", json_number(f.max_pole_radius)},
          {"poles_z", poles}};
}

}  // namespace

json design_json(const DesignResult& r) {
  const DesignSpec& spec = r.spec;
  json j;
  char hash[32];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(spec.source_hash));
  j["design"] = {{"name", spec.name},
                 {"source", spec.source_name},
                 {"source_fnv1a64", hash},
                 {"sample_rate_hz", json_number(spec.sampling.rate_hz)},
                 {"computation_delay", spec.sampling.computation_delay},
                 {"reference_hz", json_number(spec.reference.frequency_hz)},
                 {"units", "SI (m, V, s); blocks in firmware units (um, V)"}};
  j["closed_loop"] = loop_json(r.loop);
  j["stabilizer"] = {{"method", r.stabilizer.method},
                     {"fallback", r.stabilizer.fallback},
                     {"fallback_reason", r.stabilizer.fallback_reason},
                     {"rejected_hinf", r.rejected_hinf_reason},
                     {"continuous_order", r.stabilizer.continuous_order},
                     {"w2", r.stabilizer.w2_used},
                     {"continuous", zpk_json(r.stabilizer.continuous)},
                     {"discrete", zpk_json(r.stabilizer.discrete)}};
  j["hinf"] = {{"gamma", json_number(r.stabilizer.gamma)},
               {"gamma_opt", json_number(r.stabilizer.gamma_opt)},
               {"gamma_opt_lower", json_number(r.stabilizer.gamma_opt_lower)},
               {"achieved_norm", json_number(r.stabilizer.achieved_norm)},
               {"sweep_norm", json_number(r.stabilizer.sweep_norm)},
               {"loop_delay_model_s", json_number(r.stabilizer.loop_delay_s)},
               {"gamma_factor", json_number(r.stabilizer.gamma_factor)},
               {"snapped_double_poles", r.stabilizer.snapped_double_poles},
               {"discrete_gain_ratio", json_number(r.stabilizer.gain_ratio)},
               {"tustin_prewarp_rad_s", json_number(r.stabilizer.prewarp_rad_s)},
               {"synthesized", !r.stabilizer.fallback},
               {"mode", robustness_mode_name(spec.stabilizer.hinf.mode)},
               {"rho_used", json_number(r.stabilizer.rho_used)},
               {"harmonic_gain", json_number(spec.stabilizer.hinf.harmonic_gain)},
               {"rho_doublings", r.stabilizer.rho_doublings}};
  if (r.stabilizer.robust) {
    const hinf::RobustWeighting& rw = *r.stabilizer.robust;
    json steps = json::array();
    for (const auto& step : rw.iterations)
      steps.push_back({{"c", json_number(step.scale)}, {"gamma", json_number(step.gamma)}});
    j["hinf"]["robust"] = {
        {"w_delta_fit",
         {{"numerator_s", numbers(rw.fit.weight.numerator().descending())},
          {"denominator_s", numbers(rw.fit.weight.denominator().descending())},
          {"sections", rw.fit.sections},
          {"overbound_on_grid", json_number(rw.fit.overbound)},
          {"weighted_log_excess", json_number(rw.fit.weighted_log_excess)},
          {"high_frequency_gain", json_number(rw.fit.weight_high_frequency_gain)},
          {"envelope_peak", json_number(rw.fit.envelope_peak)},
          {"envelope_peak_hz", json_number(rw.fit.envelope_peak_hz)},
          {"fit_grid_points", rw.envelope.omega_rad_s.size()}}},
        {"scale_c", json_number(rw.scale)},
        {"robust_margin", json_number(spec.stabilizer.hinf.robust_margin)},
        {"synthesis_bound_gamma_over_c", json_number(rw.synthesis_bound)},
        {"iterations", steps}};
  }
  json printed = {{"present", r.printed_k.present}};
  if (r.printed_k.present) {
    printed["stable"] = r.printed_k.stable;
    printed["poles"] = complex_list(r.printed_k.closed_loop_poles);
    printed["max_real_part_rad_s"] = json_number(r.printed_k.max_real_part_rad_s);
    printed["k_zeros"] = complex_list(r.printed_k.k_zeros);
    printed["shipped"] = false;
  }
  j["printed_k"] = printed;
  const AntiwindupDesign& aw = r.antiwindup;
  j["popov"] = {{"satisfied", aw.popov.satisfied_numerically && aw.popov.satisfied_analytically},
                {"satisfied_numerically", aw.popov.satisfied_numerically},
                {"satisfied_analytically", aw.popov.satisfied_analytically},
                {"min_margin", json_number(aw.popov.min_margin)},
                {"multiplier_s", json_number(aw.popov.multiplier_s)}};
  j["antiwindup"] = {{"gamma", json_number(aw.gamma)},
                     {"beta", json_number(aw.beta_s)},
                     {"alpha", json_number(aw.alpha_s)},
                     {"f_min", json_number(aw.f_min)},
                     {"f_without_theta1", json_number(aw.f_without_theta)},
                     {"continuous_optimum",
                      {{"gamma", json_number(aw.continuous_gamma)},
                       {"beta", json_number(aw.continuous_beta_s)},
                       {"f_min", json_number(aw.continuous_f_min)}}},
                     {"theta1_s",
                      {{"numerator", numbers(aw.theta1.numerator().descending())},
                       {"denominator", numbers(aw.theta1.denominator().descending())}}},
                     {"theta2_s",
                      {{"numerator", numbers(aw.theta2.numerator().descending())},
                       {"denominator", numbers(aw.theta2.denominator().descending())}}}};
  add_antiwindup_comparisons(r, j["antiwindup"]);
  const auto& vf = r.realization.verify_f32;
  const auto& vq = r.realization.verify_q31;
  j["internal_model"] = {
      {"frequency_hz", json_number(spec.reference.frequency_hz)},
      {"realized_hz",
       {{"f32", json_number(vf.internal_model_hz)}, {"q31", json_number(vq.internal_model_hz)}}},
      {"error_mhz",
       {{"f32", json_number(1e3 * vf.internal_model_error_hz)},
        {"q31", json_number(1e3 * vq.internal_model_error_hz)}}},
      {"f2_numerator_s", numbers(r.continuous.f2_polynomial.descending())},
      {"lemma1_residual", json_number(r.lemma1_residual)}};
  j["lemma2"] = {{"max_rel_residual", json_number(r.discrete.lemma2_max_rel_residual)},
                 {"augmented_max_rel_residual", json_number(r.discrete.augmented_max_rel_residual)},
                 {"f32_max_rel_residual", json_number(vf.lemma2_max_rel_residual)},
                 {"q31_max_rel_residual", json_number(vq.lemma2_max_rel_residual)}};
  j["noise"] = {
      {"dac_rms_v_per_lsb", json_number(r.noise.dac_rms_v_per_lsb)},
      {"dac_rms_v_with_sensor_noise", json_number(r.noise.dac_rms_v_total)},
      {"dac_rms_in_dac_lsb", json_number(r.noise.dac_rms_in_dac_lsb)},
      {"controller_gain_at_10khz_v_per_m", json_number(r.noise.controller_gain_at_10khz_v_per_m)},
      {"controller_max_gain_above_2khz_v_per_m",
       json_number(r.noise.controller_max_gain_above_2khz_v_per_m)},
      {"encoder_lsb_m", json_number(spec.sensor.resolution_m)}};
  j["loop_shape"] = {
      {"s_at_f", json_number(r.loop.s_at_reference)},
      {"s_at_2f", json_number(r.loop.s_at_2f)},
      {"s_at_3f", json_number(r.loop.s_at_3f)},
      {"s_at_100hz", json_number(r.loop.s_at_100hz)},
      {"s_at_150hz", json_number(r.loop.s_at_150hz)},
      {"targets",
       {{"max_sensitivity_le_2_2", r.loop.max_sensitivity <= 2.2},
        {"s_at_2f_le_0_12", r.loop.s_at_2f <= 0.12},
        {"s_at_3f_le_0_26", r.loop.s_at_3f <= 0.26},
        {"slowest_time_constant_le_20ms", r.loop.slowest_time_constant_s <= 0.020}}}};
  const RobustnessFigures& rb = r.robustness;
  j["robustness"] = {
      {"max_stable_load_g", json_number(1e3 * rb.max_stable_load_kg)},
      {"resonance_scale_range",
       {json_number(rb.resonance_scale_min), json_number(rb.resonance_scale_max)}},
      {"certified_on_grid", rb.certified},
      {"small_gain_peak", json_number(rb.small_gain_peak)},
      {"small_gain_certified", rb.small_gain_certified},
      {"set",
       {{"loads_g", {0.0, json_number(1e3 * spec.robustness.load_max_kg)}},
        {"resonance_scales",
         {json_number(spec.robustness.resonance_scale_min),
          json_number(spec.robustness.resonance_scale_max)}},
        {"mass_split",
         "stage_physics.hpp: 0.4965 kg effective mass, 3.47 N/um at the platform "
         "(80 N/um stack through the 4.8x bridge); a load adds to the mass, a "
         "resonance scale r divides the mass by r^2 and the damping coefficient "
         "by r"},
        {"union_of", "the load family and the resonance-scale family"}}},
      {"grid",
       {{"load_points", spec.robustness.load_points},
        {"resonance_points", spec.robustness.resonance_points},
        {"all_stable", rb.certified},
        {"max_pole_radius", json_number(rb.grid_max_pole_radius)},
        {"max_real_rad_s", json_number(rb.grid_max_real_rad_s)},
        {"loop",
         "discrete: ZOH plant, one-sample computation delay, K_d and "
         "A_d/Lambda_d in double precision"}}},
      {"analytic_bound",
       {{"value", json_number(rb.small_gain_peak)},
        {"definition", "sup_w |T_d(e^jwT)| * max_set |G_r,d/G_d - 1|, unfitted envelope"},
        {"certified", rb.small_gain_certified},
        {"peak_hz", json_number(rb.small_gain_peak_hz)},
        {"t_at_peak", json_number(rb.small_gain_t_at_peak)},
        {"envelope_at_peak", json_number(rb.small_gain_envelope_at_peak)},
        {"frequency_points", rb.small_gain_points},
        {"with_k_quantization", json_number(rb.small_gain_peak_with_k_quantization)},
        {"k_quantization_rel_error", json_number(rb.k_quantization_rel_error)},
        {"set_members", rb.small_gain_set_members}}},
      {"loads_g",
       [&] {
         json a = json::array();
         for (double v : rb.loads_kg) a.push_back(json_number(1e3 * v));
         return a;
       }()},
      {"load_max_real_rad_s", numbers(rb.load_max_real_rad_s)},
      {"resonance_scales", numbers(rb.scales)},
      {"resonance_max_real_rad_s", numbers(rb.scale_max_real_rad_s)}};
  if (r.paper_mode_loop && r.paper_mode_robustness && r.stabilizer.robust) {
    // What the robust design gives up (tools/design/README.md, "Loop shape and robustness"), next
    // to the paper-weight design built with the same settings (the robust mode's starting point).
    const LoopFigures& p = *r.paper_mode_loop;
    const RobustnessFigures& pr = *r.paper_mode_robustness;
    const auto pair = [](double robust, double paper) {
      return json{{"robust", json_number(robust)}, {"paper_mode", json_number(paper)}};
    };
    j["robust_design"] = {
        {"gamma", pair(r.stabilizer.gamma, r.stabilizer.robust->paper_mode.gamma)},
        {"analytic_bound", pair(rb.small_gain_peak, pr.small_gain_peak)},
        {"max_stable_load_g", pair(1e3 * rb.max_stable_load_kg, 1e3 * pr.max_stable_load_kg)},
        {"grid_all_stable", {{"robust", rb.certified}, {"paper_mode", pr.certified}}},
        {"grid_max_pole_radius", pair(rb.grid_max_pole_radius, pr.grid_max_pole_radius)},
        {"grid_max_real_rad_s", pair(rb.grid_max_real_rad_s, pr.grid_max_real_rad_s)},
        {"resonance_scale_range",
         {{"robust", {json_number(rb.resonance_scale_min), json_number(rb.resonance_scale_max)}},
          {"paper_mode",
           {json_number(pr.resonance_scale_min), json_number(pr.resonance_scale_max)}}}},
        {"gives_up",
         {{"max_sensitivity", pair(r.loop.max_sensitivity, p.max_sensitivity)},
          {"s_at_2f", pair(r.loop.s_at_2f, p.s_at_2f)},
          {"s_at_3f", pair(r.loop.s_at_3f, p.s_at_3f)},
          {"bandwidth_hz", pair(r.loop.bandwidth_hz, p.bandwidth_hz)},
          {"slowest_pole_real_rad_s",
           pair(r.loop.slowest_pole_real_rad_s, p.slowest_pole_real_rad_s)},
          {"phase_margin_deg", pair(r.loop.phase_margin_deg, p.phase_margin_deg)},
          {"gain_margin_db", pair(r.loop.gain_margin_db, p.gain_margin_db)}}}};
  }
  j["quantized"] = realize::quantized_json(r.realization);
  j["blocks"] = realize::blocks_json(r.realization);
  return j;
}

std::vector<std::string> write_plots(const DesignResult& r, const std::filesystem::path& dir) {
  using namespace nanoservo::plot;
  std::vector<std::string> files;
  const double t = r.discrete.sample_time;
  const Zpk loop = loop_transfer(r.stabilizer.discrete, r.discrete, r.discrete.plant);
  {
    Figure f;
    f.title = r.spec.name + ": sensitivity and complementary sensitivity (discrete loop)";
    f.x = {"frequency (Hz)", true, {}, {}};
    f.y = {"magnitude", true, 1e-4, 1e2};
    f.legend_position = "bottom right";
    std::vector<double> hz, s, tm, w1, w2;
    for (double w : analysis_grid(t, 800)) {
      const lti::Complex l = frequency_response(loop, w);
      hz.push_back(w / (2 * M_PI));
      s.push_back(std::abs(1.0 / (1.0 + l)));
      tm.push_back(std::abs(l / (1.0 + l)));
      const lti::Complex sj(0.0, w);
      const auto weight = [&](const RationalWeight& rw) {
        return std::abs(rw.gain * lti::Polynomial::from_descending(rw.numerator).evaluate(sj) /
                        lti::Polynomial::from_descending(rw.denominator).evaluate(sj));
      };
      // 1/|W| scaled by γ: the bounds the H∞ norm puts on |S| and |T|.
      const double g = r.stabilizer.gamma > 0.0 ? r.stabilizer.gamma : 1.0;
      w1.push_back(g / weight(r.spec.w1));
      w2.push_back(g / weight(r.spec.w2));
    }
    f.series.push_back(series("|S|", hz, s));
    f.series.push_back(series("|T|", hz, tm));
    f.series.push_back(series("γ/|W1|", hz, w1, Style::kDashed));
    f.series.push_back(series("γ/|W2|", hz, w2, Style::kDashed));
    if (r.stabilizer.robust) {
      // Robust mode: |T| must stay below 1/W_Δ (the unfitted set envelope) for the certificate.
      std::vector<double> ehz, inv;
      const hinf::ErrorEnvelope& e = r.stabilizer.robust->envelope;
      for (std::size_t i = 0; i < e.omega_rad_s.size(); ++i) {
        if (!(e.magnitude[i] > 0.0)) continue;
        ehz.push_back(e.omega_rad_s[i] / (2 * M_PI));
        inv.push_back(1.0 / e.magnitude[i]);
      }
      f.series.push_back(series("1/W_Δ (set)", ehz, inv, Style::kDashed));
    }
    write_png(f, dir / "bode_s_t.png");
    files.push_back("bode_s_t.png");
  }
  {
    Figure f;
    f.title = "Fig. 10: f(γ) = ||W(1 + θ̃1)||∞ for several β";
    f.x = {"γ", false, {}, {}};
    f.y = {"f", false, {}, {}};
    for (std::size_t b = 0; b < r.fig10.betas_s.size(); ++b) {
      char label[64];
      std::snprintf(label, sizeof label, "β = 1/(%.0fπ) s", 1.0 / (M_PI * r.fig10.betas_s[b]));
      f.series.push_back(series(label, r.fig10.gammas, r.fig10.f[b]));
    }
    const AntiwindupDesign& prop1 = r.prop1_antiwindup ? *r.prop1_antiwindup : r.antiwindup;
    f.series.push_back(series("minimum", {prop1.gamma}, {prop1.f_min}, Style::kPoints, "black"));
    write_png(f, dir / "fig10_f_gamma.png");
    files.push_back("fig10_f_gamma.png");
  }
  {
    Figure f;
    f.title = "Popov plot of θ̃1 (25): the line through −1/k with slope 1/q";
    f.x = {"Re θ̃1(jω)", false, {}, {}};
    f.y = {"ω Im θ̃1(jω)", false, {}, {}};
    const auto& p = r.antiwindup.popov;
    f.series.push_back(series("θ̃1", p.popov_x, p.popov_y));
    double lo = 0.0;
    for (double y : p.popov_y) lo = std::min(lo, y);
    // Popov line Re + q·(ω Im)·(−1)... : x − q y = −1/k, i.e. y = (x + 1)/q.
    f.series.push_back(
        series("Popov line", {-1.0, -1.0 + p.multiplier_s * lo}, {0.0, lo}, Style::kDashed, "red"));
    write_png(f, dir / "popov.png");
    files.push_back("popov.png");
  }
  {
    Page page;
    page.columns = 2;
    page.width_px = 1200;
    page.height_px = 600;
    const auto pz_figure = [&](const std::string& title, const std::vector<lti::Complex>& poles,
                               const std::vector<lti::Complex>& zeros) {
      Figure f;
      f.title = title;
      f.x = {"Re z", false, -1.2, 1.2};
      f.y = {"Im z", false, -1.2, 1.2};
      f.equal_aspect = true;
      std::vector<double> cx, cy;
      for (double a : linspace(0.0, 2 * M_PI, 361)) {
        cx.push_back(std::cos(a));
        cy.push_back(std::sin(a));
      }
      f.series.push_back(series("", cx, cy, Style::kLines, "gray50"));
      std::vector<double> px, py, zx, zy;
      for (const auto& p : poles) {
        px.push_back(p.real());
        py.push_back(p.imag());
      }
      for (const auto& z : zeros) {
        zx.push_back(z.real());
        zy.push_back(z.imag());
      }
      Series ps = series("poles", px, py, Style::kPoints, "red");
      ps.point_type = 2;
      Series zs = series("zeros", zx, zy, Style::kPoints, "blue");
      zs.point_type = 6;
      f.series.push_back(ps);
      f.series.push_back(zs);
      return f;
    };
    const auto& k = r.realization.blocks[0];
    std::vector<lti::Complex> realized_poles, realized_zeros;
    for (const auto& section : k.sections) {
      const auto poles = realize::section_poles(section.q31.realized);
      const auto zeros = realize::section_zeros(section.q31.realized);
      realized_poles.insert(realized_poles.end(), poles.begin(), poles.end());
      realized_zeros.insert(realized_zeros.end(), zeros.begin(), zeros.end());
    }
    page.panels.push_back(
        pz_figure("K(z) designed", r.stabilizer.discrete.poles, r.stabilizer.discrete.zeros));
    page.panels.push_back(pz_figure("K(z) realized in Q31", realized_poles, realized_zeros));
    write_png(page, dir / "pole_zero_k.png");
    files.push_back("pole_zero_k.png");
  }
  return files;
}

}  // namespace nanoservo::design::model

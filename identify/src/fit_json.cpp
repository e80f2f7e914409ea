#include "pzt/identify/fit_json.hpp"

#include <cmath>
#include <cstdio>

#include "pzt/io/json_io.hpp"

namespace pzt::identify {

using nlohmann::json;

json LogFitToJson(const Model& model, const LogFit& f) {
  json state = {{"kind", InitialStateKindName(f.initial_state)}};
  if (!f.initial_state_reason.empty()) state["reason"] = f.initial_state_reason;
  const auto& states = model.InitialStates();
  for (size_t i = 0; i < states.size() && i < f.state0.size(); ++i)
    state[states[i].name] = f.state0[i];
  json j = {{"file", f.file},
            {"samples", f.samples},
            {"rmse_m", f.rmse_m},
            {"max_abs_error_m", f.max_abs_error_m},
            {"fit_percent", f.fit_percent},
            {"offset_m", f.offset_m},
            {"drift_m_per_s", f.drift_m_per_s},
            {"delay_s", f.delay_s},
            {"initial_state", state}};
  if (!f.segment.empty()) j["segment"] = f.segment;
  if (f.noise_m > 0) {
    j["noise_m"] = f.noise_m;
    j["residual_lag1"] = f.residual_lag1;
  }
  if (f.noise_model.source != "none")
    j["noise_model"] = {
        {"source", f.noise_model.source},
        {"method", "AR model fitted to the residual by Burg's method, order by AIC"},
        {"order", f.noise_model.order()},
        {"ar", f.noise_model.ar},
        {"rms_m", f.noise_model.rms},
        {"innovation_rms_m", f.noise_model.innovation_rms},
        {"bandwidth_Hz", f.noise_model.bandwidth_Hz()},
        {"low_frequency_ratio", f.noise_model.low_frequency_ratio}};
  if (f.fitted_samples > 0) {
    json lines = json::array();
    for (const SpectralLine& l : f.spectral_lines)
      lines.push_back({{"frequency_Hz", l.frequency_Hz},
                       {"amplitude_m", l.amplitude_m},
                       {"power_over_noise", l.power_over_noise},
                       {"mains", l.mains},
                       {"input_harmonic", l.input_harmonic}});
    j["spectral_lines"] = lines;
    json fitted = json::array();
    for (const FittedLine& l : f.fitted_lines)
      fitted.push_back({{"frequency_Hz", l.frequency_Hz},
                        {"amplitude_m", l.amplitude_m},
                        {"amplitude_std_error_m", l.amplitude_std_error_m},
                        {"amplitude_ci95_m", {l.amplitude_ci_low_m, l.amplitude_ci_high_m}},
                        {"phase_rad", l.phase_rad},
                        {"cosine_m", l.cosine_m},
                        {"sine_m", l.sine_m}});
    if (!f.fitted_lines.empty()) j["fitted_lines"] = fitted;
  }
  const IndependentNoise& in = f.independent_noise;
  if (in.source != "none")
    j["independent_noise"] = {{"source", in.source},
                              {"method", in.method},
                              {"rms_m", in.rms_m},
                              {"band_Hz", {in.band_low_Hz, in.band_high_Hz}},
                              {"period_samples", in.period_samples},
                              {"residual_rms_m", in.residual_rms_m},
                              {"ratio", in.ratio},
                              {"critical_ratio", in.critical_ratio},
                              {"excess", in.excess()},
                              {"excess_rms_m", in.excess_rms_m()},
                              {"below_given", in.below()}};
  return j;
}

json FitToJson(const IdentifyResult& r, const std::vector<LogFit>& validation,
               const IdentifyOptions& options) {
  json j;
  const Model& model = *r.model;
  j["model"] = model.Tag();
  j["parameters"] = model.ParametersJson(r.values);
  json units = json::object();
  for (const ParameterInfo& p : model.Parameters()) units[p.name] = p.unit;
  units["offset"] = "m";
  units["drift"] = "m/s";
  units["delay"] = "s";
  for (const ParameterInfo& p : model.InitialStates()) units[p.name] = p.unit;
  j["units"] = units;
  const Uncertainty& u = r.uncertainty;
  json std_error = json::object(), ci95 = json::object(), correlation = json::array();
  json simultaneous = json::object();
  if (u.available) {
    for (size_t i = 0; i < u.names.size(); ++i) {
      std_error[u.names[i]] = u.std_error[i];
      ci95[u.names[i]] = {u.ci_low[i], u.ci_high[i]};
      if (!std::isnan(u.simultaneous_low[i]))  // NaN: a nuisance parameter; an open end is null
        simultaneous[u.names[i]] = {u.simultaneous_low[i], u.simultaneous_high[i]};
      json row = json::array();
      for (size_t k = 0; k < u.names.size(); ++k) row.push_back(u.correlation(i, k));
      correlation.push_back(row);
    }
  }
  const bool reported = u.Reported();
  j["std_error"] = reported ? std_error : json(nullptr);
  j["ci95"] = reported ? ci95 : json(nullptr);
  j["correlation"] = reported ? correlation : json(nullptr);
  j["ci95_simultaneous"] = reported ? simultaneous : json(nullptr);
  if (u.available && u.simultaneous_family > 0 && std::isfinite(u.simultaneous_z)) {
    char z[32];
    std::snprintf(z, sizeof z, "%.3g", u.simultaneous_z);
    const std::string family = std::to_string(u.simultaneous_family);
    j["simultaneous_note"] =
        "ci95: each interval alone contains its parameter with probability 95 %. "
        "ci95_simultaneous: all " +
        family +
        " intervals of the model's free parameters contain theirs together with probability "
        ">= 95 % (Bonferroni: each at 1 - 0.05/" +
        family + ", +-" + z + " standard errors); the nuisance parameters are not in the family";
  } else {
    j["simultaneous_note"] = "no intervals: see uncertainty_note";
  }
  j["correlation_order"] = u.names;
  j["rank_deficient"] = !u.available;
  j["intervals_withheld"] = u.withheld;
  j["uncertainty_note"] = u.message;
  j["std_error_factor"] = u.std_error_factor;
  // Parameters whose ci95 ends are the profile likelihood's where it is wider than the
  // Jacobian's (an open end is null, or 0 for a positive parameter's low end).
  json profiled = json::array();
  for (size_t i = 0; i < u.profiled.size(); ++i)
    if (u.profiled[i]) profiled.push_back(u.names[i]);
  j["profiled"] = profiled;
  json identifiable = json::object(), conditional_combinations = json::object();
  for (const auto& c : u.combinations) {
    identifiable[c.name] = c.value;
    const std::string std_name = c.name.substr(0, c.name.rfind('_')) + "_std";
    identifiable[std_name] = reported ? json(c.std_error) : json(nullptr);
    const std::string stem = c.name.substr(0, c.name.rfind('_'));
    identifiable[stem + "_ci95"] = reported ? json::array({c.ci_low, c.ci_high}) : json(nullptr);
    identifiable[stem + "_ci95_simultaneous"] =
        reported ? json::array({c.simultaneous_low, c.simultaneous_high}) : json(nullptr);
    conditional_combinations[std_name] = c.std_error;
  }
  if (u.withheld)
    j["conditional_uncertainty"] = {
        {"note",
         "valid only if the model describes the log(s) and the minimum is global, which the "
         "fit contradicts (uncertainty_note says how: its RMSE over its noise estimate, or a "
         "lower cost found by the profile likelihood)"},
        {"std_error", std_error},
        {"ci95", ci95},
        {"ci95_simultaneous", simultaneous},
        {"correlation", correlation},
        {"identifiable", conditional_combinations}};
  identifiable["note"] = r.identifiability_note;
  j["identifiable"] = identifiable;
  j["free"] = r.free;
  j["fixed"] = r.fixed;
  j["logs"] = json::array();
  for (const LogFit& f : r.logs) j["logs"].push_back(LogFitToJson(model, f));
  j["validation"] = json::array();
  for (const LogFit& f : validation) j["validation"].push_back(LogFitToJson(model, f));
  json linear = {{"model", "x = g u + offset (static, offset per log)"},
                 {"g_m_per_V", r.linear.gain_m_per_V},
                 {"logs", json::array()},
                 {"validation", json::array()}};
  for (const LogFit& f : r.linear.logs) linear["logs"].push_back(LogFitToJson(model, f));
  for (const LogFit& f : r.linear.validation)
    linear["validation"].push_back(LogFitToJson(model, f));
  j["linear_baseline"] = linear;
  json diagnostics = {{"noise_m", r.diagnostics.noise_m},
                      {"rmse_over_noise", r.diagnostics.rmse_over_noise},
                      {"warnings", r.diagnostics.warnings}};
  j["diagnostics"] = diagnostics;
  json misfit = json::array();
  for (const MisfitFinding& f : r.misfit.findings)
    misfit.push_back({{"log", f.log},
                      {"kind", f.kind},
                      {"statistic", f.statistic},
                      {"dof", f.dof},
                      {"critical", f.threshold},
                      {"fired", f.fired}});
  j["misfit"] = {{"fired", r.misfit.Fired()},
                 {"level", kMisfitLevel},
                 {"description", r.misfit.Describe()},
                 {"tests", misfit}};
  // Which noise is used for what: the intervals and the misfit test whiten by each log's
  // noise model (fitted to its residual); an independent level, where there is one, checks it.
  std::string check = "none";
  for (const LogFit& f : r.logs)
    if (f.independent_noise.source != "none") check = f.independent_noise.source;
  j["noise"] = {{"intervals", "noise_model of each log: an AR model fitted to its residual"},
                {"check", check},
                {"sensor_noise_m", options.sensor_noise_m},
                {"sensor_noise_bandwidth_Hz", options.sensor_noise_bandwidth_Hz},
                {"fit_lines", options.fit_lines}};
  j["delay_search"] = {
      {"how", r.delay.how}, {"max_samples", options.delay_search_samples}, {"note", r.delay.note}};
  if (r.delay.how == "profiled" || r.delay.how == "fitted") {
    j["delay_search"]["statistic"] = r.delay.statistic;
    j["delay_search"]["critical"] = r.delay.critical;
    j["delay_search"]["profile_cost_um2"] = r.delay.profile_cost_um2;
    j["delay_search"]["least_cost_samples"] = r.delay.samples;
  }
  j["initial_state"] = InitialStateChoiceName(options.initial_state);
  j["input_hold"] = InputHoldName(options.model.input_hold);
  j["skip_samples"] = options.skip_samples;
  j["loss"] = {{"kind", LossKindName(options.loss)}, {"scale_m", options.loss_scale_m}};
  if (options.loss != LossKind::kNone) j["loss"]["down_weighted_samples"] = r.down_weighted;
  j["termination"] = r.termination;
  j["converged"] = r.converged;
  j["iterations"] = r.iterations;
  j["total_iterations"] = r.total_iterations;
  j["starts"] = r.starts;
  j["search_skipped"] = r.search_skipped;
  j["screened_starts"] = r.screened;
  j["best_start"] = r.best_start;
  j["escalated_starts"] = r.escalated;
  j["regridded_starts"] = r.regridded;
  j["second_search"] = r.second_search;
  // The RK4 step as evaluated: the fastest pole's step halved step_halvings times.
  j["step_halvings"] = r.step_halvings;
  j["stability_fraction"] = r.model_options.stability_fraction;
  j["seed"] = options.seed;
  j["final_cost_um2"] = r.final_cost;
  j["wall_time_s"] = r.wall_time_s;
  return j;
}

}  // namespace pzt::identify

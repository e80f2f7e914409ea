#include "pzt/identify/fit_json.hpp"

#include <cmath>

#include "pzt/core/json_io.hpp"

namespace pzt::identify {

using nlohmann::json;

json LogFitToJson(const LogFit& f) {
  return {{"file", f.file},
          {"samples", f.samples},
          {"rmse_m", f.rmse_m},
          {"max_abs_error_m", f.max_abs_error_m},
          {"fit_percent", f.fit_percent},
          {"offset_m", f.offset_m},
          {"h0_m", f.h0_m},
          {"delay_s", f.delay_s}};
}

json FitToJson(const IdentifyResult& r, const std::vector<LogFit>& validation,
               const IdentifyOptions& options) {
  json j;
  j["model"] = "piezo-stage";
  json parameters = StageToJson(r.parameters);
  j["parameters"] = parameters;
  j["units"] = {{"m", "kg"},     {"b", "N s/m"},  {"k", "N/m"},     {"d", "m/V"},
                {"alpha", "-"},  {"beta", "1/V"}, {"gamma", "1/V"}, {"n", "-"},
                {"offset", "m"}, {"h0", "m"},     {"delay", "s"}};
  const Uncertainty& u = r.uncertainty;
  json std_error = json::object(), ci95 = json::object(), correlation = json::array();
  if (u.available) {
    for (size_t i = 0; i < u.names.size(); ++i) {
      std_error[u.names[i]] = u.std_error[i];
      ci95[u.names[i]] = {u.ci_low[i], u.ci_high[i]};
      json row = json::array();
      for (size_t k = 0; k < u.names.size(); ++k) row.push_back(u.correlation(i, k));
      correlation.push_back(row);
    }
  }
  j["std_error"] = u.available ? std_error : json(nullptr);
  j["ci95"] = u.available ? ci95 : json(nullptr);
  j["correlation"] = u.available ? correlation : json(nullptr);
  j["correlation_order"] = u.names;
  j["rank_deficient"] = !u.available;
  j["uncertainty_note"] = u.message;
  j["identifiable"] = {{"m_over_k_s2", u.m_over_k_s2},
                       {"b_over_k_s", u.b_over_k_s},
                       {"m_over_k_std", u.available ? json(u.m_over_k_std) : json(nullptr)},
                       {"b_over_k_std", u.available ? json(u.b_over_k_std) : json(nullptr)},
                       {"note", r.identifiability_note}};
  j["free"] = r.free;
  j["fixed"] = r.fixed;
  j["logs"] = json::array();
  for (const LogFit& f : r.logs) j["logs"].push_back(LogFitToJson(f));
  j["validation"] = json::array();
  for (const LogFit& f : validation) j["validation"].push_back(LogFitToJson(f));
  json linear = {{"model", "x = g u + offset (static, offset per log)"},
                 {"g_m_per_V", r.linear.gain_m_per_V},
                 {"logs", json::array()},
                 {"validation", json::array()}};
  for (const LogFit& f : r.linear.logs) linear["logs"].push_back(LogFitToJson(f));
  for (const LogFit& f : r.linear.validation) linear["validation"].push_back(LogFitToJson(f));
  j["linear_baseline"] = linear;
  j["loss"] = {{"kind", LossKindName(options.loss)}, {"scale_m", options.loss_scale_m}};
  j["termination"] = r.termination;
  j["converged"] = r.converged;
  j["iterations"] = r.iterations;
  j["total_iterations"] = r.total_iterations;
  j["starts"] = r.starts;
  j["best_start"] = r.best_start;
  j["seed"] = options.seed;
  j["final_cost_um2"] = r.final_cost;
  j["wall_time_s"] = r.wall_time_s;
  return j;
}

}  // namespace pzt::identify

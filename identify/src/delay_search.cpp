#include "delay_search.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/identify/diagnostics.hpp"
#include "start_solver.hpp"

namespace pzt::identify::detail {

namespace {

// The delay-like misfit finding furthest beyond its critical value (null: none beyond it).
const MisfitFinding* DelayEvidence(const MisfitReport& misfit) {
  const MisfitFinding* strongest = nullptr;
  for (const MisfitFinding& f : misfit.findings)
    if (f.kind == "delay" && f.dof > 0 && f.statistic > f.threshold &&
        (!strongest || f.statistic / f.threshold > strongest->statistic / strongest->threshold))
      strongest = &f;
  return strongest;
}

// Refits of the profile: iterations at most (each starts from its neighbour's minimum).
constexpr int kProfileIterations = 30;
// The refit with the delay free keeps positive parameters within this factor of the profile's.
constexpr double kRefitRange = 1.5;
// ... and at most this many iterations (it starts next to its minimum).
constexpr int kRefitIterations = 50;

// The least cost with the delay held at each of 0 .. max_samples sample intervals of the
// first log (0: the first fit's own cost), the rest refitted from the neighbouring delay's
// minimum; the physical values at the least cost through *best_values.
std::vector<double> ProfileDelay(const std::vector<StageLog>& logs, const ParameterSpec& spec,
                                 const IdentifyOptions& options, const IdentifyResult& first,
                                 int max_samples, std::vector<double>* best_values,
                                 int* iterations) {
  const double dt = logs.front().MedianInterval_s();
  std::vector<double> cost = {first.final_cost};
  *best_values = first.values;
  std::vector<double> values = first.values;
  std::vector<InitialStateKind> kinds;
  for (const LogFit& f : first.logs) kinds.push_back(f.initial_state);
  std::vector<std::vector<double>> nuisance;  // SI units, per log
  for (const LogFit& f : first.logs) {
    std::vector<double> v = {f.offset_m, f.drift_m_per_s, f.delay_s};
    for (double s : f.state0) v.push_back(std::isfinite(s) ? s : 0.0);
    nuisance.push_back(v);
  }
  IdentifyOptions held_options = options;
  held_options.model = first.model_options;
  held_options.progress_stream = nullptr;
  for (int d = 1; d <= max_samples; ++d) {
    ParameterSpec held = spec;
    held.nuisance[kDelay].value = d * dt;
    const StartSolver solver(logs, held, held_options);
    std::vector<std::vector<double>> start = nuisance;
    for (size_t l = 0; l < start.size(); ++l) {
      start[l][kDelay] = d * dt;
      for (size_t i = 0; i < start[l].size(); ++i) start[l][i] /= solver.NuisanceUnit(i);
    }
    const SolveSettings settings{std::min(options.max_iterations, kProfileIterations),
                                 options.function_tolerance, 0};
    const std::unique_ptr<Run> run =
        solver.Solve(solver.full(), kinds, values, start, settings, 0, 1, INFINITY);
    *iterations += run->iterations();
    if (!run->usable()) break;  // the model cannot be simulated there: the profile ends
    cost.push_back(run->summary.final_cost);
    values = solver.PhysicalValues(*run);
    for (size_t l = 0; l < nuisance.size(); ++l) nuisance[l] = solver.NuisanceSI(*run, l);
    if (cost.back() <= *std::min_element(cost.begin(), cost.end() - 1)) *best_values = values;
  }
  return cost;
}

InitialStateChoice ChoiceOf(const IdentifyResult& fit, InitialStateChoice given) {
  const InitialStateKind kind = fit.logs.front().initial_state;
  for (const LogFit& f : fit.logs)
    if (f.initial_state != kind) return given;
  switch (kind) {
    case InitialStateKind::kRest:
      return InitialStateChoice::kRest;
    case InitialStateKind::kZeroHistory:
      return InitialStateChoice::kZeroHistory;
    case InitialStateKind::kEstimate:
      return InitialStateChoice::kEstimate;
  }
  return given;
}

}  // namespace

IdentifyResult SearchDelay(const std::vector<StageLog>& logs, const ParameterSpec& spec,
                           const IdentifyOptions& options, IdentifyResult first,
                           const IdentifyAsGiven& identify) {
  const ParameterSetting& delay = spec.nuisance[kDelay];
  DelaySearch& search = first.delay;
  if (delay.free) {
    search.how = "free";
    return first;
  }
  if (delay.value != 0.0) {
    search.how = "given";
    return first;
  }
  search.how = "zero";
  const MisfitFinding* evidence = DelayEvidence(first.misfit);
  // Nothing to search with no iterations (the result is the start) or no evidence.
  // Only a fit the misfit test finds wrong is searched: delay-like structure too small to move
  // a parameter by kMaxShift standard errors does not make the parameters wrong (hum beside a
  // multisine is significant in the delay family, and its fit right).
  if (options.delay_search_samples == 0 || options.max_iterations == 0 || !evidence ||
      !first.misfit.Fired())
    return first;
  search.how = "profiled";
  search.statistic = evidence->statistic;
  search.critical = evidence->threshold;
  std::vector<double> values;
  int iterations = 0;
  search.profile_cost_um2 =
      ProfileDelay(logs, spec, options, first, options.delay_search_samples, &values, &iterations);
  first.total_iterations += iterations;
  const std::vector<double>& cost = search.profile_cost_um2;
  search.samples = int(std::min_element(cost.begin(), cost.end()) - cost.begin());
  std::ostringstream note;
  note.precision(3);
  note << "the residual with the delay at 0 has delay-like structure (chi^2 " << search.statistic
       << ", critical " << search.critical << "), so the delay was profiled over 0-"
       << cost.size() - 1 << " samples: cost";
  for (double c : cost) note << " " << c;
  note << " um^2";
  if (search.samples == 0) {
    search.note = note.str() + "; the least at 0, which is kept";
    return first;
  }
  // A least cost that puts the fastest pole beyond the samples' Nyquist frequency is m/k
  // taking up what happens within a sample (hum beside a multisine did), not a delay; its
  // refit would also be slow (the integration steps follow the pole).
  const double nyquist_rad_per_s = M_PI / logs.front().MedianInterval_s();
  if (first.model->FastestPole_rad_per_s(values) > nyquist_rad_per_s) {
    note << "; the least at " << search.samples << " samples puts the fastest pole beyond the "
         << "Nyquist frequency, which is no delay, so the delay stays 0";
    search.note = note.str();
    return first;
  }
  // The fit again with the delay free, from the profile's least-cost delay and values.
  ParameterSpec free_delay = spec;
  free_delay.nuisance[kDelay].free = true;
  free_delay.nuisance[kDelay].value = search.samples * logs.front().MedianInterval_s();
  // The refit stays within a factor kRefitRange of the profile's values (positive parameters):
  // a delay moves m/k by tens of percent, and a refit that runs further (hum beside a
  // multisine sent m/k beyond the Nyquist frequency, where the integration steps make every
  // evaluation many times dearer) is no delay's. One that ends on such a bound is not kept.
  const std::vector<ParameterInfo>& params = first.model->Parameters();
  std::vector<std::pair<double, double>> range(spec.physical.size(), {-INFINITY, INFINITY});
  for (size_t i = 0; i < spec.physical.size(); ++i) {
    ParameterSetting& p = free_delay.physical[i];
    if (!spec.physical[i].free) continue;
    p.value = values[i];
    if (!params[i].positive) continue;
    range[i] = {values[i] / kRefitRange, values[i] * kRefitRange};
    p.lower = std::max(p.lower, range[i].first);
    p.upper = std::min(p.upper, range[i].second);
  }
  IdentifyOptions refit = options;
  refit.initial_state = ChoiceOf(first, options.initial_state);
  refit.max_iterations = std::min(options.max_iterations, kRefitIterations);
  IdentifyResult fitted;
  try {
    fitted = identify(free_delay, refit);
  } catch (const InvalidArgument&) {
    search.note = note.str() + "; the refit with the delay free failed, so the delay stays 0";
    return first;
  }
  // The trade-off with m is the reason for the search, and the intervals were profiled with
  // the delay free (their ends the profile likelihood's where it is wider): a note, not a
  // warning that they are unreliable.
  std::vector<std::string>& warnings = fitted.diagnostics.warnings;
  for (const std::string& w : DelayTradeOffWarnings(fitted.uncertainty)) {
    const auto at = std::find(warnings.begin(), warnings.end(), w);
    if (at != warnings.end()) warnings.erase(at);
  }
  // The delay is kept only where the fit with it explains the log at least as well by every
  // check: a lower cost, no warning the fit without it did not have, no misfit it did not
  // show. Elsewhere (hum beside a multisine: the delay took up the hum, and m/k went beyond
  // the Nyquist frequency) the delay-like structure was something else.
  bool on_range = false;
  for (size_t i = 0; i < range.size() && i < fitted.values.size(); ++i)
    for (double bound : {range[i].first, range[i].second})
      on_range = on_range || (std::isfinite(bound) &&
                              std::abs(fitted.values[i] - bound) <= 1e-6 * std::abs(bound));
  if (on_range)
    fitted.diagnostics.warnings.insert(fitted.diagnostics.warnings.begin(),
                                       "a parameter ended a factor " +
                                           std::to_string(int(kRefitRange)) +
                                           " from the delay profile's value (the refit's range)");
  if (on_range || !(fitted.final_cost < first.final_cost) ||
      fitted.diagnostics.warnings.size() > first.diagnostics.warnings.size() ||
      (fitted.misfit.Fired() && !first.misfit.Fired())) {
    note << "; the least at " << search.samples << " samples, but the fit with the delay free "
         << "from there explains the log no better ("
         << (fitted.diagnostics.warnings.empty()
                 ? std::string("cost ") + std::to_string(fitted.final_cost) + " um^2"
                 : fitted.diagnostics.warnings.front())
         << "), so the delay stays 0";
    search.note = note.str();
    first.total_iterations += fitted.total_iterations;
    return first;
  }
  note << "; the least at " << search.samples << " samples, so the delay was fitted free from "
       << "there (its intervals hold its trade-off with m/k and b/k): "
       << fitted.logs.front().delay_s << " s";
  const Uncertainty& u = fitted.uncertainty;
  for (size_t i = 0; i < u.names.size() && u.available && u.correlation.rows() > 0; ++i)
    for (size_t j = 0; j < u.names.size() && u.names[i].rfind("delay[", 0) == 0; ++j)
      if (u.names[j] == "m")
        note << "; " << u.names[i] << " and m correlate at " << u.correlation(i, j)
             << ", which the intervals of m/k and b/k hold";
  search.how = "fitted";
  search.note = note.str();
  fitted.delay = search;
  fitted.starts += first.starts;
  fitted.total_iterations += first.total_iterations;
  fitted.screened = first.screened;
  fitted.screening_iterations = first.screening_iterations;
  fitted.search_skipped = first.search_skipped;
  fitted.escalated = first.escalated;
  fitted.regridded = first.regridded;
  fitted.second_search = first.second_search;
  fitted.wall_time_s += first.wall_time_s;
  for (size_t l = 0; l < fitted.logs.size() && l < first.logs.size(); ++l)
    fitted.logs[l].initial_state_reason = first.logs[l].initial_state_reason;
  return fitted;
}

}  // namespace pzt::identify::detail

#include "pzt/identify/identify.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "delay_search.hpp"
#include "global_search.hpp"
#include "line_refit.hpp"
#include "noise_check.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/identify/independent_noise.hpp"
#include "pzt/identify/model_cost.hpp"

namespace pzt::identify {

double IdentifyMemory_bytes(const std::vector<StageLog>& logs, const ParameterSpec& spec,
                            const IdentifyOptions& options) {
  // Per sample: the solver's input (t, u) 16, the scoring's prediction, simulated output and
  // rate, residual and the step check's two predictions ~56, vector growth and the allocator's
  // slack ~24. A free delay keeps the simulated output and its rate as Jets (up to 12 doubles
  // each); a robust loss, Ceres' per-sample Jacobian (both blocks, before and after the
  // manifold, the solver's copy and its QR: ~ 4 x 14 doubles) and residual vectors.
  constexpr double kBase_bytes = 96.0, kDelay_bytes = 2 * 12 * 8.0, kRobust_bytes = 4 * 14 * 8.0;
  // The final residual check (noise models, sandwich, misfit test) holds the residual and
  // streams the Jacobian's rows (ResidualSums): the residual 8, the misfit test's rest of it 8,
  // Burg's two prediction errors 16, the spikes' magnitudes and their sorted copy 16 (not all
  // at once). All told ~90 bytes per sample measured between the 300k- and 3M-sample
  // triangles (scripts/identify_long.sh), against 136 estimated.
  constexpr double kResidualCheck_bytes = 40.0;
  // The program, Ceres, the decimated screening copies (~48 MB measured). The estimate is
  // high: the 10M-sample triangle measured ~52 bytes per sample besides the log and the fixed
  // part (scripts/identify_long.sh), so a refusal is not a close call.
  constexpr double kFixed_bytes = 64e6;
  double samples = 0.0;
  for (const StageLog& log : logs) samples += double(log.size());
  double per_sample = kBase_bytes + kResidualCheck_bytes;
  if (spec.nuisance[kDelay].free) per_sample += kDelay_bytes;
  if (options.loss != LossKind::kNone) per_sample += kRobust_bytes;
  if (options.fit_lines) per_sample += 24.0;  // the logs less their lines, a copy
  return kFixed_bytes + samples * per_sample;
}

namespace {

// The first search's fit kept after a second search: its intervals were not profiled.
void NoteUnprofiled(IdentifyResult* result) {
  if (result->uncertainty.Reported())
    result->uncertainty.message +=
        "; the Jacobian's ends throughout (this first search's fit was kept after a second "
        "search, and its intervals were not checked against the profile likelihood)";
}

// The spec with the model's from_logs parameters that the user did not set fixed at their values
// from the training logs (ParameterInfo::from_logs).
ParameterSpec WithValuesFromLogs(const std::vector<StageLog>& logs, const ParameterSpec& spec) {
  const auto& params = spec.model->Parameters();
  std::vector<double> values(params.size());
  bool any = false;
  for (size_t i = 0; i < params.size(); ++i) {
    values[i] = spec.physical[i].HasValue() ? spec.physical[i].value : params[i].default_value;
    any = any || (params[i].from_logs && !spec.physical[i].HasValue());
  }
  if (!any) return spec;
  values = spec.model->ValuesFromLogs(logs, values);
  ParameterSpec resolved = spec;
  for (size_t i = 0; i < params.size(); ++i)
    if (params[i].from_logs && !spec.physical[i].HasValue()) resolved.physical[i].value = values[i];
  return resolved;
}

// Identify with the delay as the spec says: the search and fit, and a second search after it
// when it says so.
IdentifyResult IdentifyAsGiven(const std::vector<StageLog>& logs, const ParameterSpec& spec,
                               const IdentifyOptions& options) {
  IdentifyResult result = detail::GlobalSearch::SearchAndFit(logs, spec, options, false);
  // The second search keeps the better of the two fits.
  if (!detail::SecondSearchFollows(options, result)) return result;
  IdentifyOptions wider = options;
  wider.initial_state = InitialStateChoice::kEstimate;
  wider.screening_starts = 2 * options.screening_starts;
  wider.seed = options.seed * 0x9e3779b97f4a7c15ull + 0x2545f4914f6cdd1dull;
  IdentifyResult again;
  try {
    again = detail::GlobalSearch::SearchAndFit(logs, spec, wider, true);
  } catch (const InvalidArgument&) {
    NoteUnprofiled(&result);
    return result;  // no start of the second search was usable: the first fit stands
  }
  std::ostringstream why;
  why.precision(3);
  double lag1 = 0.0;
  for (const LogFit& f : result.logs) lag1 = std::max(lag1, std::abs(f.residual_lag1));
  why << "; the fit did not leave white noise in this window (RMSE "
      << result.diagnostics.rmse_over_noise << " x the noise, lag-1 correlation " << lag1
      << "), so a second global search ran ("
      << (again.search_skipped ? "its default start's fit left white noise"
                               : std::to_string(wider.screening_starts) + " draws")
      << "): RMSE " << again.diagnostics.rmse_over_noise << " x the noise, "
      << (again.diagnostics.rmse_over_noise < result.diagnostics.rmse_over_noise
              ? "which is kept"
              : "not better, so the first is kept");
  IdentifyResult& kept =
      again.diagnostics.rmse_over_noise < result.diagnostics.rmse_over_noise ? again : result;
  const IdentifyResult& other = &kept == &again ? result : again;
  for (size_t l = 0; l < kept.logs.size(); ++l)
    kept.logs[l].initial_state_reason = result.logs[l].initial_state_reason + why.str();
  // The starts count as one list, the first search's first.
  if (&kept == &again) kept.best_start += result.starts;
  kept.starts += other.starts;
  kept.screened += other.screened;
  kept.screening_iterations += other.screening_iterations;
  kept.total_iterations += other.total_iterations;
  kept.escalated += other.escalated;
  kept.regridded += other.regridded;
  if (&kept == &result) NoteUnprofiled(&kept);
  kept.second_search = true;
  kept.search_skipped = false;  // the first search ran
  kept.wall_time_s = result.wall_time_s + again.wall_time_s;
  return std::move(kept);
}

}  // namespace

IdentifyResult Identify(const std::vector<StageLog>& logs, const ParameterSpec& given_spec,
                        const IdentifyOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const ParameterSpec spec = WithValuesFromLogs(logs, given_spec);
  const auto identify = [&](const std::vector<StageLog>& on) {
    return detail::SearchDelay(on, spec, options, IdentifyAsGiven(on, spec, options),
                               [&](const ParameterSpec& s, const IdentifyOptions& o) {
                                 return IdentifyAsGiven(on, s, o);
                               });
  };
  IdentifyResult result = identify(logs);
  std::vector<StageLog> less_lines;  // --fit-lines: the logs less their fitted lines
  if (options.fit_lines)
    result = detail::RefitWithLines(logs, std::move(result), identify, &less_lines);
  CheckIndependentNoise(options.fit_lines ? less_lines : logs, options, &result);
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace pzt::identify
#include "pzt/identify/identify.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "global_search.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/identify/model_cost.hpp"

namespace pzt::identify {

LossKind ParseLossKind(const std::string& name) { return ParseName(kLossKindNames, "loss", name); }
std::string LossKindName(LossKind kind) { return NameOf(kLossKindNames, kind); }

InitialStateChoice ParseInitialStateChoice(const std::string& name) {
  return ParseName(kInitialStateChoiceNames, "--initial-state", name);
}
std::string InitialStateChoiceName(InitialStateChoice choice) {
  return NameOf(kInitialStateChoiceNames, choice);
}

void IdentifyOptions::Validate() const {
  if (!(loss_scale_m > 0 && std::isfinite(loss_scale_m)))
    ThrowViolation("IdentifyOptions::loss_scale_m", loss_scale_m, "loss_scale_m > 0");
  if (multistart < 0) ThrowViolation("IdentifyOptions::multistart", multistart, ">= 0");
  if (screening_starts < 0)
    ThrowViolation("IdentifyOptions::screening_starts", screening_starts, ">= 0");
  if (abandon_after_iterations < 0)
    ThrowViolation("IdentifyOptions::abandon_after_iterations", abandon_after_iterations, ">= 0");
  if (!(multistart_spread > 1))
    ThrowViolation("IdentifyOptions::multistart_spread", multistart_spread, "> 1");
  if (max_iterations < 0) ThrowViolation("IdentifyOptions::max_iterations", max_iterations, ">= 0");
  if (!(function_tolerance >= 0))
    ThrowViolation("IdentifyOptions::function_tolerance", function_tolerance, ">= 0");
  if (!(parameter_tolerance >= 0))
    ThrowViolation("IdentifyOptions::parameter_tolerance", parameter_tolerance, ">= 0");
  if (!(gradient_tolerance >= 0))
    ThrowViolation("IdentifyOptions::gradient_tolerance", gradient_tolerance, ">= 0");
  if (threads < 1) ThrowViolation("IdentifyOptions::threads", threads, ">= 1");
  model.Validate();
}

InitialStateKind ChooseInitialState(const StageLog& log, InitialStateChoice choice,
                                    std::string* reason) {
  auto say = [&](const std::string& why) {
    if (reason) *reason = why;
  };
  switch (choice) {
    case InitialStateChoice::kRest:
      say("--initial-state rest");
      return InitialStateKind::kRest;
    case InitialStateChoice::kZeroHistory:
      say("--initial-state zero-history");
      return InitialStateKind::kZeroHistory;
    case InitialStateChoice::kEstimate:
      say("--initial-state estimate");
      return InitialStateKind::kEstimate;
    case InitialStateChoice::kAuto:
      break;
  }
  if (log.after_gap) {
    say("auto: this segment starts after a gap in the time column, mid-run, so its state at the "
        "first sample is estimated (estimate)");
    return InitialStateKind::kEstimate;
  }
  const auto [lo, hi] = std::minmax_element(log.u_V.begin(), log.u_V.end());
  const double range = std::max({*hi - *lo, std::abs(*hi), std::abs(*lo), 1e-300});
  const double u0 = log.u_V.front();
  const std::string unit = log.input_unit.empty() ? "" : " " + log.input_unit;
  std::ostringstream why;
  why.precision(3);
  if (std::abs(u0) > 0.02 * range) {
    why << "auto: the log starts at u = " << u0 << unit << ", " << 100 * std::abs(u0) / range
        << " % of the input range away from 0, so it is taken as a jump from rest at 0" << unit
        << " (zero-history); use --initial-state estimate for a window cut from a longer run";
    say(why.str());
    return InitialStateKind::kZeroHistory;
  }
  why << "auto: the log starts at u = " << u0 << unit
      << ", within 2 % of the input range of 0: at rest in equilibrium (rest)";
  say(why.str());
  return InitialStateKind::kRest;
}

std::vector<double> PredictOutput(const Model& model, const std::vector<double>& values,
                                  const StageLog& log, const std::vector<double>& nuisance,
                                  InitialStateKind kind, const ModelOptions& options) {
  const SampledSignal input(log.t_s, log.u_V, log.file);
  const SimulationInput in{&input, kind, &options};
  std::vector<double> y, rate;
  const double delay = nuisance[kDelay];
  if (!model.Simulate(values, in, nuisance.data() + kNuisanceBase, &y,
                      delay != 0.0 ? &rate : nullptr))
    throw InvalidArgument(log.file + ": the model diverges on this log's input");
  std::vector<double> prediction(log.size());
  for (size_t i = 0; i < log.size(); ++i) {
    const double delayed =
        delay != 0.0 ? InterpolateOutput(log.t_s, y, rate, log.t_s[i] - delay) : y[i];
    prediction[i] = delayed + nuisance[kOffset] + nuisance[kDrift] * (log.t_s[i] - log.t_s[0]);
  }
  return prediction;
}

LogFit ScoreFit(const StageLog& log, const std::vector<double>& prediction, size_t skip) {
  LogFit fit;
  fit.file = log.file;
  fit.segment = log.segment;
  fit.samples = log.size();
  skip = std::min(skip, log.size() - 1);
  const double n = double(log.size() - skip);
  double mean = 0;
  for (size_t i = skip; i < log.size(); ++i) mean += log.y_m[i] / n;
  double sse = 0, sst = 0;
  for (size_t i = skip; i < log.size(); ++i) {
    const double e = log.y_m[i] - prediction[i];
    sse += e * e;
    sst += (log.y_m[i] - mean) * (log.y_m[i] - mean);
    fit.max_abs_error_m = std::max(fit.max_abs_error_m, std::abs(e));
  }
  fit.rmse_m = std::sqrt(sse / n);
  fit.fit_percent = sst > 0 ? 100.0 * (1.0 - std::sqrt(sse / sst)) : 0.0;
  return fit;
}

LogFit EvaluateOnLog(const Model& model, const std::vector<double>& values, const StageLog& log,
                     double delay_s, InitialStateKind kind, const ModelOptions& options,
                     std::vector<double>* prediction_m) {
  std::vector<double> nuisance(kNuisanceBase + model.InitialStates().size(), 0.0);
  nuisance[kDelay] = delay_s;
  std::vector<double> prediction = PredictOutput(model, values, log, nuisance, kind, options);
  double offset = 0;
  for (size_t i = 0; i < log.size(); ++i) offset += log.y_m[i] - prediction[i];
  offset /= log.size();
  for (double& p : prediction) p += offset;
  LogFit fit = ScoreFit(log, prediction);
  fit.offset_m = offset;
  fit.delay_s = delay_s;
  fit.initial_state = kind;
  fit.state0.assign(model.InitialStates().size(), 0.0);
  if (prediction_m) *prediction_m = std::move(prediction);
  return fit;
}

double IdentifyMemory_bytes(const std::vector<StageLog>& logs, const ParameterSpec& spec,
                            const IdentifyOptions& options) {
  // Per sample: the solver's input (t, u) 16, the scoring's prediction, simulated output and
  // rate, residual and the step check's two predictions ~56, vector growth and the allocator's
  // slack ~24. A free delay keeps the simulated output and its rate as Jets (up to 12 doubles
  // each); a robust loss, Ceres' per-sample Jacobian (both blocks, before and after the
  // manifold, the solver's copy and its QR: ~ 4 x 14 doubles) and residual vectors.
  constexpr double kBase_bytes = 96.0, kDelay_bytes = 2 * 12 * 8.0, kRobust_bytes = 4 * 14 * 8.0;
  // The final residual check (noise models, sandwich, misfit test) evaluates every sample's
  // residual and Jacobian row (StartSolver::CheckResidual): ~2.2 KB per sample measured on the
  // 1M- and 300k-sample triangles (scripts/identify_long.sh), allowed 2.4 KB.
  constexpr double kResidualCheck_bytes = 2400.0;
  // The program, Ceres, the decimated screening copies (~48 MB measured). The estimate is
  // high: the 10M-sample triangle measured ~52 bytes per sample besides the log and the fixed
  // part (scripts/identify_long.sh), so a refusal is not a close call.
  constexpr double kFixed_bytes = 64e6;
  double samples = 0.0;
  for (const StageLog& log : logs) samples += double(log.size());
  double per_sample = kBase_bytes + kResidualCheck_bytes;
  if (spec.nuisance[kDelay].free) per_sample += kDelay_bytes;
  if (options.loss != LossKind::kNone) per_sample += kRobust_bytes;
  return kFixed_bytes + samples * per_sample;
}

LinearBaseline FitLinearBaseline(const std::vector<StageLog>& logs,
                                 const std::vector<StageLog>& validation) {
  // Pooled slope with an offset per log: within-log covariances over within-log variances.
  double suy = 0, suu = 0;
  for (const StageLog& log : logs) {
    double mu = 0, my = 0;
    for (size_t i = 0; i < log.size(); ++i) {
      mu += log.u_V[i];
      my += log.y_m[i];
    }
    mu /= log.size();
    my /= log.size();
    for (size_t i = 0; i < log.size(); ++i) {
      suy += (log.u_V[i] - mu) * (log.y_m[i] - my);
      suu += (log.u_V[i] - mu) * (log.u_V[i] - mu);
    }
  }
  LinearBaseline base;
  base.gain_m_per_V = suu > 0 ? suy / suu : 0.0;
  auto score = [&](const StageLog& log) {
    std::vector<double> prediction(log.size());
    double offset = 0;
    for (size_t i = 0; i < log.size(); ++i) offset += log.y_m[i] - base.gain_m_per_V * log.u_V[i];
    offset /= log.size();
    for (size_t i = 0; i < log.size(); ++i) prediction[i] = base.gain_m_per_V * log.u_V[i] + offset;
    LogFit fit = ScoreFit(log, prediction);
    fit.offset_m = offset;
    return fit;
  };
  for (const StageLog& log : logs) base.logs.push_back(score(log));
  for (const StageLog& log : validation) base.validation.push_back(score(log));
  return base;
}

namespace {

// The first search's fit kept after a second search: its intervals were not profiled.
void NoteUnprofiled(IdentifyResult* result) {
  if (result->uncertainty.Reported())
    result->uncertainty.message +=
        "; the Jacobian's ends throughout (this first search's fit was kept after a second "
        "search, and its intervals were not checked against the profile likelihood)";
}

}  // namespace

IdentifyResult Identify(const std::vector<StageLog>& logs, const ParameterSpec& spec,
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

}  // namespace pzt::identify
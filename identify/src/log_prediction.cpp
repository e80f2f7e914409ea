#include "pzt/identify/log_prediction.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/identify/model_cost.hpp"

namespace pzt::identify {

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
                                  InitialStateKind kind, const ModelOptions& options,
                                  const SampledSignal* input) {
  std::unique_ptr<SampledSignal> copy;
  if (!input) input = (copy = std::make_unique<SampledSignal>(log.t_s, log.u_V, log.file)).get();
  const SimulationInput in{input, kind, &options};
  std::vector<double> y, rate;
  const double delay = nuisance[kDelay];
  if (!model.Simulate(values, in, nuisance.data() + kNuisanceBase, &y,
                      delay != 0.0 ? &rate : nullptr))
    throw InvalidArgument(log.file + ": the model diverges on this log's input");
  copy.reset();
  // Without a delay in place (a long log's memory); with one from the output and its rate.
  std::vector<double> delayed_output;
  if (delay != 0.0) delayed_output.resize(log.size());
  std::vector<double>& prediction = delay != 0.0 ? delayed_output : y;
  for (size_t i = 0; i < log.size(); ++i) {
    const double delayed =
        delay != 0.0 ? InterpolateOutput(log.t_s, y, rate, log.t_s[i] - delay) : y[i];
    prediction[i] = delayed + nuisance[kOffset] + nuisance[kDrift] * (log.t_s[i] - log.t_s[0]);
  }
  return std::move(prediction);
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

}  // namespace pzt::identify

#include "pzt/identify/identify.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <ostream>
#include <random>
#include <sstream>

#include <ceres/ceres.h>

#include "pzt/core/errors.hpp"
#include "pzt/identify/log_cost.hpp"
#include "pzt/identify/model_cost.hpp"

namespace pzt::identify {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// One start: the parameter blocks Ceres works on, and the problem that owns the costs.
struct Run {
  std::vector<double> physical;  // solver coordinates
  std::vector<std::vector<double>> nuisance;
  std::unique_ptr<ceres::Problem> problem;
  ceres::Solver::Summary summary;
  bool usable() const {
    return summary.termination_type != ceres::FAILURE && std::isfinite(summary.final_cost) &&
           summary.IsSolutionUsable();
  }
};

class ProgressPrinter : public ceres::IterationCallback {
 public:
  ProgressPrinter(const IdentifyOptions& options, Clock::time_point start, int start_index,
                  int starts)
      : options_(options), start_(start), index_(start_index), starts_(starts) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    const double elapsed = Seconds(start_);
    if (options_.progress_stream && elapsed >= options_.progress_after_s)
      *options_.progress_stream << "pzt identify: start " << index_ + 1 << "/" << starts_
                                << ", iteration " << s.iteration << ", cost " << s.cost
                                << " um^2, elapsed " << elapsed << " s" << std::endl;
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const IdentifyOptions& options_;
  Clock::time_point start_;
  int index_, starts_;
};

std::shared_ptr<const ceres::LossFunction> MakeLoss(const IdentifyOptions& o) {
  const double a = o.loss_scale_m * kResidualPerMetre;
  switch (o.loss) {
    case LossKind::kHuber:
      return std::make_shared<ceres::HuberLoss>(a);
    case LossKind::kCauchy:
      return std::make_shared<ceres::CauchyLoss>(a);
    case LossKind::kNone:
      break;
  }
  return nullptr;
}

// Stops a start that is not heading for a better minimum than the best one so far: after
// `patience` iterations, a start whose cost is above `margin` times the best final cost and
// fell by less than 1 % in its last iteration has stalled in a worse basin. Hopeless starts
// then cost a few iterations instead of a full descent; descending ones go on.
class EarlyAbandonment : public ceres::IterationCallback {
 public:
  EarlyAbandonment(double best_cost, int patience, double margin)
      : best_(best_cost), patience_(patience), margin_(margin) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    const bool stalled = s.step_is_successful ? s.cost_change < 0.01 * s.cost : true;
    if (s.iteration >= patience_ && s.cost > margin_ * best_ && stalled) {
      abandoned_ = true;
      return ceres::SOLVER_ABORT;
    }
    return ceres::SOLVER_CONTINUE;
  }
  bool abandoned() const { return abandoned_; }

 private:
  double best_;
  int patience_;
  double margin_;
  bool abandoned_ = false;
};

// Fixes, bounds and manifolds of one block. free(i): whether slot i is estimated;
// internal(i, v): a value in solver coordinates.
template <class Free, class Internal>
void Constrain(ceres::Problem& problem, std::vector<double>& block,
               const std::vector<ParameterSetting>& settings, Free free, Internal internal) {
  const int n = static_cast<int>(block.size());
  std::vector<int> fixed;
  for (int i = 0; i < n; ++i) {
    if (!free(i)) {
      fixed.push_back(i);
      continue;
    }
    const double lo = internal(i, settings[i].lower), hi = internal(i, settings[i].upper);
    if (std::isfinite(lo)) problem.SetParameterLowerBound(block.data(), i, lo);
    if (std::isfinite(hi)) problem.SetParameterUpperBound(block.data(), i, hi);
  }
  if (static_cast<int>(fixed.size()) == n)
    problem.SetParameterBlockConstant(block.data());
  else if (!fixed.empty())
    problem.SetManifold(block.data(), new ceres::SubsetManifold(n, fixed));
}

// SI value of nuisance slot i from solver coordinates, and back.
double NuisanceUnit(const Model& model, size_t i) {
  return i < kNuisanceBase ? kNuisanceUnit[i] : model.InitialStates()[i - kNuisanceBase].scale;
}

}  // namespace

LossKind ParseLossKind(const std::string& name) {
  if (name == "none") return LossKind::kNone;
  if (name == "huber") return LossKind::kHuber;
  if (name == "cauchy") return LossKind::kCauchy;
  throw InvalidArgument("unknown loss '" + name + "'; valid: none, huber, cauchy");
}

std::string LossKindName(LossKind kind) {
  switch (kind) {
    case LossKind::kHuber:
      return "huber";
    case LossKind::kCauchy:
      return "cauchy";
    case LossKind::kNone:
      break;
  }
  return "none";
}

InitialStateChoice ParseInitialStateChoice(const std::string& name) {
  for (InitialStateChoice c : {InitialStateChoice::kAuto, InitialStateChoice::kRest,
                               InitialStateChoice::kZeroHistory, InitialStateChoice::kEstimate})
    if (InitialStateChoiceName(c) == name) return c;
  throw InvalidArgument("unknown --initial-state '" + name +
                        "'; valid: auto, rest, zero-history, estimate");
}

std::string InitialStateChoiceName(InitialStateChoice choice) {
  switch (choice) {
    case InitialStateChoice::kAuto:
      return "auto";
    case InitialStateChoice::kRest:
      return InitialStateKindName(InitialStateKind::kRest);
    case InitialStateChoice::kZeroHistory:
      return InitialStateKindName(InitialStateKind::kZeroHistory);
    case InitialStateChoice::kEstimate:
      return InitialStateKindName(InitialStateKind::kEstimate);
  }
  return "?";
}

void IdentifyOptions::Validate() const {
  if (!(loss_scale_m > 0 && std::isfinite(loss_scale_m)))
    ThrowViolation("IdentifyOptions::loss_scale_m", loss_scale_m, "loss_scale_m > 0");
  if (multistart < 0) ThrowViolation("IdentifyOptions::multistart", multistart, ">= 0");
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

IdentifyResult Identify(const std::vector<StageLog>& logs, const ParameterSpec& spec,
                        const IdentifyOptions& options) {
  spec.Validate();
  options.Validate();
  if (logs.empty()) throw InvalidArgument("Identify: no logs to fit");
  for (const StageLog& log : logs) CheckStageLog(log, 3);
  const Clock::time_point t_start = Clock::now();
  const Model& model = *spec.model;
  const std::vector<ParameterInfo>& params = model.Parameters();
  const size_t P = params.size(), Q = spec.nuisance.size();

  IdentifyResult result;
  result.model = spec.model;
  std::vector<InitialStateKind> kinds;
  std::vector<std::string> reasons(logs.size());
  for (size_t l = 0; l < logs.size(); ++l)
    kinds.push_back(ChooseInitialState(logs[l], options.initial_state, &reasons[l]));

  std::vector<SampledSignal> inputs;
  inputs.reserve(logs.size());
  for (const StageLog& log : logs) inputs.emplace_back(log.t_s, log.u_V, log.file);
  std::vector<bool> given(P);
  std::vector<double> values(P);
  for (size_t i = 0; i < P; ++i) {
    given[i] = spec.physical[i].HasValue();
    values[i] = given[i] ? spec.physical[i].value : params[i].default_value;
  }
  std::vector<double> start_values =
      model.DefaultStart(logs, given, values, kinds.front(), options.model);
  for (size_t i = 0; i < P; ++i)
    start_values[i] = std::clamp(start_values[i], spec.physical[i].lower, spec.physical[i].upper);
  const auto loss = MakeLoss(options);
  const bool with_delay = spec.nuisance[kDelay].free;

  // Nuisance values in SI: given ones as given, the offset at the mean residual of the start
  // model, the rest 0.
  auto nuisance_start = [&](size_t l) {
    std::vector<double> v(Q, 0.0);
    for (size_t i = 0; i < Q; ++i)
      if (spec.nuisance[i].HasValue()) v[i] = spec.nuisance[i].value;
    if (!spec.nuisance[kOffset].HasValue()) {
      std::vector<double> zero = v;
      zero[kOffset] = 0.0;
      std::vector<double> x;
      try {
        x = PredictOutput(model, start_values, logs[l], zero, kinds[l], options.model);
      } catch (const InvalidArgument&) {
        x.assign(logs[l].size(), 0.0);  // the solver reports a start it cannot evaluate
      }
      for (size_t i = options.skip_samples; i < x.size(); ++i)
        v[kOffset] += (logs[l].y_m[i] - x[i]) / double(x.size() - options.skip_samples);
    }
    for (size_t i = 0; i < Q; ++i)
      v[i] =
          std::clamp(v[i], spec.nuisance[i].lower, spec.nuisance[i].upper) / NuisanceUnit(model, i);
    return v;
  };
  std::vector<std::vector<double>> nuisance_starts;
  for (size_t l = 0; l < logs.size(); ++l) nuisance_starts.push_back(nuisance_start(l));

  // best_cost: the best final cost of the earlier starts (infinity for the first).
  auto solve = [&](const std::vector<double>& physical_values, int index, int starts,
                   double best_cost) {
    auto run = std::make_unique<Run>();
    for (size_t i = 0; i < P; ++i) run->physical.push_back(ToSolver(params[i], physical_values[i]));
    run->nuisance = nuisance_starts;
    ceres::Problem::Options problem_options;
    run->problem = std::make_unique<ceres::Problem>(problem_options);
    ceres::Problem& problem = *run->problem;
    for (size_t l = 0; l < logs.size(); ++l) {
      LogCostSpec cost_spec{&inputs[l], &logs[l].y_m,
                            SimulationInput{&inputs[l], kinds[l], &options.model}, with_delay,
                            options.skip_samples};
      ceres::CostFunction* cost = model.MakeCost(cost_spec);
      if (loss) cost = new PerSampleLoss(cost, loss);
      problem.AddResidualBlock(cost, nullptr, run->physical.data(), run->nuisance[l].data());
    }
    Constrain(
        problem, run->physical, spec.physical, [&](int i) { return spec.physical[i].free; },
        [&](int i, double v) { return ToSolver(params[i], v); });
    for (size_t l = 0; l < logs.size(); ++l)
      Constrain(
          problem, run->nuisance[l], spec.nuisance,
          [&](int i) { return spec.NuisanceFree(i, kinds[l]); },
          [&](int i, double v) { return v / NuisanceUnit(model, i); });
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_QR;
    solver.max_num_iterations = options.max_iterations;
    solver.function_tolerance = options.function_tolerance;
    solver.parameter_tolerance = options.parameter_tolerance;
    solver.gradient_tolerance = options.gradient_tolerance;
    solver.num_threads = options.threads;
    solver.logging_type = ceres::SILENT;
    ProgressPrinter progress(options, t_start, index, starts);
    solver.callbacks.push_back(&progress);
    EarlyAbandonment abandon(best_cost, options.abandon_after_iterations, 1.5);
    if (std::isfinite(best_cost) && options.abandon_after_iterations > 0)
      solver.callbacks.push_back(&abandon);
    ceres::Solve(solver, &problem, &run->summary);
    return run;
  };

  const int starts = 1 + options.multistart;
  double nyquist_rad_per_s = INFINITY;
  for (const StageLog& log : logs)
    nyquist_rad_per_s = std::min(nyquist_rad_per_s, M_PI / log.MedianInterval_s());
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::unique_ptr<Run> best;
  result.starts = starts;
  for (int s = 0; s < starts; ++s) {
    std::vector<double> v = start_values;
    // A draw whose fastest pole is beyond the samples' Nyquist frequency is drawn again (up
    // to 20 times): the log cannot resolve such a start, and simulating it costs many steps.
    for (int draw = 0; s > 0 && draw < 20; ++draw) {
      v = start_values;
      const double spread = std::log(options.multistart_spread);
      for (size_t i = 0; i < P; ++i) {
        if (!spec.physical[i].free) continue;
        if (params[i].positive)
          v[i] *= std::exp(unit(rng) * spread * params[i].start_spread);
        else
          v[i] += unit(rng) * std::abs(v[i]);
        v[i] = std::clamp(v[i], spec.physical[i].lower, spec.physical[i].upper);
      }
      if (model.FastestPole_rad_per_s(v) <= nyquist_rad_per_s) break;
    }
    std::unique_ptr<Run> run = solve(v, s, starts, best ? best->summary.final_cost : INFINITY);
    result.total_iterations += static_cast<int>(run->summary.iterations.size()) - 1;
    if (run->usable() && (!best || run->summary.final_cost < best->summary.final_cost)) {
      best = std::move(run);
      result.best_start = s;
    }
  }
  if (!best)
    throw InvalidArgument(
        "identify: no start gave a usable fit (the model diverged or could not be evaluated "
        "at every start); give start values with --start or --spec, or bounds");

  for (size_t i = 0; i < P; ++i)  // fixed values exactly as given, not through exp(log(v))
    result.values.push_back(spec.physical[i].free ? FromSolver(params[i], best->physical[i])
                                                  : spec.physical[i].value);
  std::vector<FreeCoordinate> free;
  for (size_t i = 0; i < P; ++i) {
    const std::string& name = params[i].name;
    (spec.physical[i].free ? result.free : result.fixed).push_back(name);
    if (spec.physical[i].free)
      free.push_back({best->physical.data(), static_cast<int>(i), name, result.values[i],
                      params[i].positive, params[i].scale});
  }
  const std::vector<std::string> nuisance_names = spec.NuisanceNames();
  size_t samples = 0;
  for (size_t l = 0; l < logs.size(); ++l) {
    const std::vector<double>& nu = best->nuisance[l];
    std::vector<double> si(Q);
    for (size_t i = 0; i < Q; ++i) {
      si[i] = nu[i] * NuisanceUnit(model, i);
      const std::string name = nuisance_names[i] + "[" + std::to_string(l) + "]";
      const bool is_free = spec.NuisanceFree(i, kinds[l]);
      (is_free ? result.free : result.fixed).push_back(name);
      if (is_free)
        free.push_back(
            {nu.data(), static_cast<int>(i), name, si[i], false, NuisanceUnit(model, i)});
    }
    const std::vector<double> prediction =
        PredictOutput(model, result.values, logs[l], si, kinds[l], options.model);
    LogFit fit = ScoreFit(logs[l], prediction, options.skip_samples);
    std::vector<double> residual;
    for (size_t i = options.skip_samples; i < logs[l].size(); ++i)
      residual.push_back(logs[l].y_m[i] - prediction[i]);
    fit.noise_m = EstimateNoise_m(residual);
    fit.residual_lag1 = LagOneCorrelation(residual);
    fit.sample_interval_s = logs[l].MedianInterval_s();
    fit.offset_m = si[kOffset];
    fit.drift_m_per_s = si[kDrift];
    fit.delay_s = si[kDelay];
    fit.initial_state = kinds[l];
    fit.initial_state_reason = reasons[l];
    // States the kind does not use are null in the output, not a misleading 0.
    for (size_t i = kNuisanceBase; i < Q; ++i)
      fit.state0.push_back(
          spec.NuisanceFree(i, kinds[l]) || spec.nuisance[i].HasValue() ? si[i] : std::nan(""));
    result.logs.push_back(fit);
    samples += logs[l].size() - std::min(options.skip_samples, logs[l].size());
  }
  result.identifiability_note = spec.IdentifiabilityNote();
  result.uncertainty = ComputeUncertainty(*best->problem, free, samples, best->summary.final_cost,
                                          model, best->physical.data());
  result.termination = ceres::TerminationTypeToString(best->summary.termination_type);
  result.converged = best->summary.termination_type == ceres::CONVERGENCE;
  result.iterations = static_cast<int>(best->summary.iterations.size()) - 1;
  result.final_cost = best->summary.final_cost;
  result.solver_report = best->summary.BriefReport();
  result.diagnostics = Diagnose(result, spec, options.model);
  result.wall_time_s = Seconds(t_start);
  return result;
}

}  // namespace pzt::identify

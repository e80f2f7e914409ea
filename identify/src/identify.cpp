#include "pzt/identify/identify.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <ostream>
#include <random>

#include <ceres/ceres.h>

#include "pzt/core/errors.hpp"
#include "pzt/identify/default_start.hpp"
#include "pzt/identify/log_cost.hpp"

namespace pzt::identify {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// One start: the parameter blocks Ceres works on, and the problem that owns the costs.
struct Run {
  std::array<double, kPhysicalCount> physical;  // solver coordinates
  std::vector<std::array<double, kNuisanceCount>> nuisance;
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

// Fixes, bounds and manifolds of one block. internal(i, v) maps a value to solver coordinates.
template <size_t N, class Internal>
void Constrain(ceres::Problem& problem, double* block,
               const std::array<ParameterSetting, N>& settings, Internal internal) {
  std::vector<int> fixed;
  for (size_t i = 0; i < N; ++i) {
    if (!settings[i].free) {
      fixed.push_back(static_cast<int>(i));
      continue;
    }
    const double lo = internal(i, settings[i].lower), hi = internal(i, settings[i].upper);
    if (std::isfinite(lo)) problem.SetParameterLowerBound(block, static_cast<int>(i), lo);
    if (std::isfinite(hi)) problem.SetParameterUpperBound(block, static_cast<int>(i), hi);
  }
  if (fixed.size() == N)
    problem.SetParameterBlockConstant(block);
  else if (!fixed.empty())
    problem.SetManifold(block, new ceres::SubsetManifold(static_cast<int>(N), fixed));
}

double PhysicalInternal(size_t i, double value) {
  if (!IsLogParameter(static_cast<int>(i))) return value;
  return value > 0 ? std::log(value) : -INFINITY;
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

void ModelOptions::Validate() const {
  if (!(stability_fraction > 0 && stability_fraction <= 2.5))
    ThrowViolation("ModelOptions::stability_fraction", stability_fraction,
                   "0 < stability_fraction <= 2.5 (RK4 is unstable beyond |h lambda| = 2.78)");
  if (max_substeps < 1) ThrowViolation("ModelOptions::max_substeps", max_substeps, ">= 1");
  if (!(divergence_limit_m > 0))
    ThrowViolation("ModelOptions::divergence_limit_m", divergence_limit_m, "> 0");
}

void IdentifyOptions::Validate() const {
  if (!(loss_scale_m > 0 && std::isfinite(loss_scale_m)))
    ThrowViolation("IdentifyOptions::loss_scale_m", loss_scale_m, "loss_scale_m > 0");
  if (multistart < 0) ThrowViolation("IdentifyOptions::multistart", multistart, ">= 0");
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

std::vector<double> PredictOutput(const StageParams& params, const StageLog& log, double offset_m,
                                  double h0_m, double delay_s, const ModelOptions& model) {
  const SampledSignal input(log.t_s, log.u_V, log.file);
  const double nuisance[kNuisanceCount] = {offset_m, h0_m, delay_s};
  std::vector<double> prediction(log.size());
  if (!PredictLog(params, input, nuisance, delay_s != 0.0, model,
                  [&](size_t i, double p) { prediction[i] = p; }))
    throw InvalidArgument(log.file + ": the model diverges on this log's input");
  return prediction;
}

LogFit ScoreFit(const StageLog& log, const std::vector<double>& prediction) {
  LogFit fit;
  fit.file = log.file;
  fit.samples = log.size();
  double mean = 0;
  for (double y : log.y_m) mean += y;
  mean /= log.size();
  double sse = 0, sst = 0;
  for (size_t i = 0; i < log.size(); ++i) {
    const double e = log.y_m[i] - prediction[i];
    sse += e * e;
    sst += (log.y_m[i] - mean) * (log.y_m[i] - mean);
    fit.max_abs_error_m = std::max(fit.max_abs_error_m, std::abs(e));
  }
  fit.rmse_m = std::sqrt(sse / log.size());
  fit.fit_percent = sst > 0 ? 100.0 * (1.0 - std::sqrt(sse / sst)) : 0.0;
  return fit;
}

LogFit EvaluateOnLog(const StageParams& params, const StageLog& log, double delay_s,
                     const ModelOptions& model, std::vector<double>* prediction_m) {
  std::vector<double> prediction = PredictOutput(params, log, 0.0, 0.0, delay_s, model);
  double offset = 0;
  for (size_t i = 0; i < log.size(); ++i) offset += log.y_m[i] - prediction[i];
  offset /= log.size();
  for (double& p : prediction) p += offset;
  LogFit fit = ScoreFit(log, prediction);
  fit.offset_m = offset;
  fit.delay_s = delay_s;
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

  std::vector<SampledSignal> inputs;
  inputs.reserve(logs.size());
  for (const StageLog& log : logs) inputs.emplace_back(log.t_s, log.u_V, log.file);
  const std::array<double, kPhysicalCount> start_values = DefaultStart(logs, spec, options.model);
  const auto loss = MakeLoss(options);
  const bool with_delay = spec.nuisance[2].free;

  // The offset starts at the mean residual of the start model, h0 and delay at 0.
  const StageParams start_stage = StageFromPhysical(start_values, spec.n);
  auto nuisance_start = [&](size_t l) {
    double offset = 0;
    std::vector<double> x = PredictOutput(start_stage, logs[l], 0.0, 0.0, 0.0, options.model);
    for (size_t i = 0; i < x.size(); ++i) offset += (logs[l].y_m[i] - x[i]) / x.size();
    const std::array<double, kNuisanceCount> automatic = {offset, 0.0, 0.0};
    std::array<double, kNuisanceCount> v;
    for (int i = 0; i < kNuisanceCount; ++i) {
      const ParameterSetting& s = spec.nuisance[i];
      const double value = std::clamp(s.HasValue() ? s.value : automatic[i], s.lower, s.upper);
      v[i] = value / kNuisanceUnit[i];
    }
    return v;
  };
  std::vector<std::array<double, kNuisanceCount>> nuisance_starts;
  for (size_t l = 0; l < logs.size(); ++l) nuisance_starts.push_back(nuisance_start(l));

  auto solve = [&](const std::array<double, kPhysicalCount>& physical_values, int index,
                   int starts) {
    auto run = std::make_unique<Run>();
    for (int i = 0; i < kPhysicalCount; ++i)
      run->physical[i] = PhysicalInternal(i, physical_values[i]);
    run->nuisance = nuisance_starts;
    ceres::Problem::Options problem_options;
    run->problem = std::make_unique<ceres::Problem>(problem_options);
    ceres::Problem& problem = *run->problem;
    for (size_t l = 0; l < logs.size(); ++l) {
      LogCostFunctor functor{&inputs[l], &logs[l].y_m, spec.n, with_delay, options.model};
      ceres::CostFunction* cost = MakeLogCost(functor);
      if (loss) cost = new PerSampleLoss(cost, loss);
      problem.AddResidualBlock(cost, nullptr, run->physical.data(), run->nuisance[l].data());
    }
    Constrain(problem, run->physical.data(), spec.physical, PhysicalInternal);
    for (size_t l = 0; l < logs.size(); ++l)
      Constrain(problem, run->nuisance[l].data(), spec.nuisance,
                [](size_t i, double v) { return v / kNuisanceUnit[i]; });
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
    ceres::Solve(solver, &problem, &run->summary);
    return run;
  };

  const int starts = 1 + options.multistart;
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::unique_ptr<Run> best;
  IdentifyResult result;
  result.starts = starts;
  for (int s = 0; s < starts; ++s) {
    std::array<double, kPhysicalCount> values = start_values;
    if (s > 0) {
      const double spread = std::log(options.multistart_spread);
      for (int i = 0; i < kPhysicalCount; ++i) {
        if (!spec.physical[i].free) continue;
        if (IsLogParameter(i))
          values[i] *= std::exp(unit(rng) * spread * (i < 2 ? 2.0 : 1.0));
        else
          values[i] += unit(rng) * 0.5 * (values[5] + values[6]);
        values[i] = std::clamp(values[i], spec.physical[i].lower, spec.physical[i].upper);
      }
    }
    std::unique_ptr<Run> run = solve(values, s, starts);
    result.total_iterations += static_cast<int>(run->summary.iterations.size()) - 1;
    if (run->usable() && (!best || run->summary.final_cost < best->summary.final_cost)) {
      best = std::move(run);
      result.best_start = s;
    }
  }
  if (!best)
    throw InvalidArgument(
        "identify: no start gave a usable fit (the model diverged or could not be evaluated "
        "at every start); give start values with --spec, or bounds");

  std::array<double, kPhysicalCount> physical;
  for (int i = 0; i < kPhysicalCount; ++i) physical[i] = FromInternal(i, best->physical[i]);
  result.parameters = StageFromPhysical(physical, spec.n);
  std::vector<FreeCoordinate> free;
  for (int i = 0; i < kPhysicalCount; ++i) {
    const std::string& name = PhysicalNames()[i];
    (spec.physical[i].free ? result.free : result.fixed).push_back(name);
    if (spec.physical[i].free)
      free.push_back({best->physical.data(), i, name, physical[i], IsLogParameter(i), 1.0});
  }
  size_t samples = 0;
  for (size_t l = 0; l < logs.size(); ++l) {
    const auto& nu = best->nuisance[l];
    for (int i = 0; i < kNuisanceCount; ++i) {
      const std::string name = NuisanceNames()[i] + "[" + std::to_string(l) + "]";
      (spec.nuisance[i].free ? result.free : result.fixed).push_back(name);
      if (spec.nuisance[i].free)
        free.push_back({nu.data(), i, name, nu[i] * kNuisanceUnit[i], false, kNuisanceUnit[i]});
    }
    const std::vector<double> prediction =
        PredictOutput(result.parameters, logs[l], nu[0] * kNuisanceUnit[0],
                      nu[1] * kNuisanceUnit[1], nu[2] * kNuisanceUnit[2], options.model);
    LogFit fit = ScoreFit(logs[l], prediction);
    fit.offset_m = nu[0] * kNuisanceUnit[0];
    fit.h0_m = nu[1] * kNuisanceUnit[1];
    fit.delay_s = nu[2] * kNuisanceUnit[2];
    result.logs.push_back(fit);
    samples += logs[l].size();
  }
  result.identifiability_note = spec.IdentifiabilityNote();
  result.uncertainty = ComputeUncertainty(*best->problem, free, samples, best->summary.final_cost,
                                          best->physical.data());
  result.termination = ceres::TerminationTypeToString(best->summary.termination_type);
  result.converged = best->summary.termination_type == ceres::CONVERGENCE;
  result.iterations = static_cast<int>(best->summary.iterations.size()) - 1;
  result.final_cost = best->summary.final_cost;
  result.solver_report = best->summary.BriefReport();
  result.wall_time_s = Seconds(t_start);
  return result;
}

}  // namespace pzt::identify

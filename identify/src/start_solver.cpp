#include "start_solver.hpp"

#include <algorithm>
#include <ostream>
#include <stdexcept>

#include "pzt/core/errors.hpp"
#include "pzt/identify/diagnostics.hpp"
#include "pzt/identify/log_cost.hpp"
#include "pzt/identify/model_cost.hpp"
#include "pzt/identify/uncertainty.hpp"

namespace pzt::identify::detail {

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

namespace {

// Where run keeps free coordinate f.
double* Slot(Run& run, const FreeCoordinate& f) {
  if (f.block == run.physical.data()) return &run.physical[f.index];
  for (std::vector<double>& block : run.nuisance)
    if (f.block == block.data()) return &block[f.index];
  throw std::logic_error("Slot: a coordinate outside the run's blocks");
}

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

// The fit's model options: the given ones, with the derivatives of the free parameters.
ModelOptions FitModelOptions(const ParameterSpec& spec, const IdentifyOptions& options) {
  ModelOptions model_options = options.model;
  model_options.free_parameters.clear();
  for (const ParameterSetting& s : spec.physical) model_options.free_parameters.push_back(s.free);
  return model_options;
}

double SlowestNyquist_rad_per_s(const std::vector<StageLog>& logs) {
  double nyquist_rad_per_s = INFINITY;
  for (const StageLog& log : logs)
    nyquist_rad_per_s = std::min(nyquist_rad_per_s, M_PI / log.MedianInterval_s());
  return nyquist_rad_per_s;
}

}  // namespace

std::vector<double> Coordinates(const std::vector<FreeCoordinate>& free) {
  std::vector<double> x;
  for (const FreeCoordinate& f : free) x.push_back(f.block[f.index]);
  return x;
}

double CostAt(Run& run, const std::vector<FreeCoordinate>& free, const std::vector<double>& x) {
  const std::vector<double> saved = Coordinates(free);
  for (size_t j = 0; j < free.size(); ++j) *Slot(run, free[j]) = x[j];
  double cost = INFINITY;
  const bool ok =
      run.problem->Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
  for (size_t j = 0; j < free.size(); ++j) *Slot(run, free[j]) = saved[j];
  return ok && std::isfinite(cost) ? cost : INFINITY;
}

StartSolver::StartSolver(const std::vector<StageLog>& logs, const ParameterSpec& spec,
                         const IdentifyOptions& options)
    : logs_(logs),
      spec_(spec),
      options_(options),
      t_start_(Clock::now()),
      model_(*spec.model),
      params_(model_.Parameters()),
      P_(params_.size()),
      Q_(spec.nuisance.size()),
      model_options_(FitModelOptions(spec, options)),
      loss_(MakeLoss(options)),
      with_delay_(spec.nuisance[kDelay].free),
      full_(MakeLogSet(1)),
      nyquist_rad_per_s_(SlowestNyquist_rad_per_s(logs)) {}

double StartSolver::NuisanceUnit(size_t i) const {
  return i < kNuisanceBase ? kNuisanceUnit[i] : model_.InitialStates()[i - kNuisanceBase].scale;
}

std::vector<double> StartSolver::NuisanceSI(const Run& run, size_t l) const {
  std::vector<double> si(Q_);
  for (size_t i = 0; i < Q_; ++i) si[i] = run.nuisance[l][i] * NuisanceUnit(i);
  return si;
}

LogSet StartSolver::MakeLogSet(size_t stride) const {
  LogSet set;
  set.model = model_options_;
  auto inputs = std::make_shared<std::vector<SampledSignal>>();
  auto decimated = std::make_shared<std::vector<std::vector<double>>>(logs_.size());
  inputs->reserve(logs_.size());
  for (size_t l = 0; l < logs_.size(); ++l) {
    const StageLog& log = logs_[l];
    std::vector<double> t, u;
    for (size_t i = 0; i < log.size(); i += stride) {
      t.push_back(log.t_s[i]);
      u.push_back(log.u_V[i]);
      if (stride > 1) (*decimated)[l].push_back(log.y_m[i]);
    }
    inputs->emplace_back(std::move(t), std::move(u), log.file);
    set.y_m.push_back(stride > 1 ? &(*decimated)[l] : &log.y_m);
  }
  set.inputs = std::move(inputs);
  if (stride > 1) set.decimated_y_m = std::move(decimated);
  set.skip = (options_.skip_samples + stride - 1) / stride;
  return set;
}

std::vector<double> StartSolver::ClampedDefaultStart(const std::vector<bool>& given,
                                                     const std::vector<double>& values,
                                                     InitialStateKind kind) const {
  std::vector<double> start = model_.DefaultStart(logs_, given, values, kind, model_options_);
  for (size_t i = 0; i < P_; ++i)
    start[i] = std::clamp(start[i], spec_.physical[i].lower, spec_.physical[i].upper);
  return start;
}

std::vector<std::vector<double>> StartSolver::NuisanceStart(
    const std::vector<InitialStateKind>& kind, const std::vector<double>& physical) const {
  std::vector<std::vector<double>> starts;
  for (size_t l = 0; l < logs_.size(); ++l) {
    std::vector<double> v(Q_, 0.0);
    for (size_t i = 0; i < Q_; ++i)
      if (spec_.nuisance[i].HasValue()) v[i] = spec_.nuisance[i].value;
    if (!spec_.nuisance[kOffset].HasValue()) {
      std::vector<double> zero = v;
      zero[kOffset] = 0.0;
      std::vector<double> x;
      try {
        x = PredictOutput(model_, physical, logs_[l], zero, kind[l], model_options_,
                          &(*full_.inputs)[l]);
      } catch (const InvalidArgument&) {
        x.assign(logs_[l].size(), 0.0);  // the solver reports a start it cannot evaluate
      }
      for (size_t i = options_.skip_samples; i < x.size(); ++i)
        v[kOffset] += (logs_[l].y_m[i] - x[i]) / double(x.size() - options_.skip_samples);
    }
    for (size_t i = 0; i < Q_; ++i)
      v[i] = std::clamp(v[i], spec_.nuisance[i].lower, spec_.nuisance[i].upper) / NuisanceUnit(i);
    starts.push_back(v);
  }
  return starts;
}

LogCostSpec StartSolver::CostSpec(const LogSet& set, size_t l, InitialStateKind kind,
                                  bool reduced) const {
  const SampledSignal* input = &(*set.inputs)[l];
  LogCostSpec cost_spec{input,       set.y_m[l], SimulationInput{input, kind, &set.model},
                        with_delay_, set.skip,   model_options_.free_parameters};
  for (size_t i = kNuisanceBase; i < Q_; ++i)
    cost_spec.differentiated.push_back(spec_.NuisanceFree(i, kind));
  for (size_t i = 0; i < kNuisanceBase; ++i)
    cost_spec.base_free.push_back(spec_.NuisanceFree(i, kind));
  cost_spec.reduced = reduced;
  return cost_spec;
}

std::unique_ptr<ceres::Problem> StartSolver::BuildProblem(const LogSet& set,
                                                          const std::vector<InitialStateKind>& kind,
                                                          Run& run, int held, bool reduced) const {
  auto problem = std::make_unique<ceres::Problem>(ceres::Problem::Options());
  for (size_t l = 0; l < set.size(); ++l) {
    ceres::CostFunction* cost = model_.MakeCost(CostSpec(set, l, kind[l], reduced));
    if (loss_) cost = new PerSampleLoss(cost, loss_);
    problem->AddResidualBlock(cost, nullptr, run.physical.data(), run.nuisance[l].data());
  }
  Constrain(
      *problem, run.physical, spec_.physical,
      [&](int i) { return spec_.physical[i].free && i != held; },
      [&](int i, double v) { return ToSolver(params_[i], v); });
  for (size_t l = 0; l < set.size(); ++l)
    Constrain(
        *problem, run.nuisance[l], spec_.nuisance,
        [&](int i) { return spec_.NuisanceFree(i, kind[l]); },
        [&](int i, double v) { return v / NuisanceUnit(i); });
  return problem;
}

std::unique_ptr<Run> StartSolver::Solve(const LogSet& set,
                                        const std::vector<InitialStateKind>& kind,
                                        const std::vector<double>& start_physical,
                                        const std::vector<std::vector<double>>& nuisance,
                                        const SolveSettings& settings, int index, int starts,
                                        double best_cost, int held) const {
  auto run = std::make_unique<Run>();
  for (size_t i = 0; i < P_; ++i) run->physical.push_back(ToSolver(params_[i], start_physical[i]));
  run->nuisance = nuisance;
  run->set = &set;
  run->held = held;
  run->problem = BuildProblem(set, kind, *run, held, !loss_);  // a robust loss weighs samples
  ceres::Problem& problem = *run->problem;
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = settings.max_iterations;
  solver.function_tolerance = settings.function_tolerance;
  solver.parameter_tolerance = options_.parameter_tolerance;
  solver.gradient_tolerance = options_.gradient_tolerance;
  solver.num_threads = options_.threads;
  solver.logging_type = ceres::SILENT;
  ProgressPrinter progress(options_, t_start_, index, starts);
  solver.callbacks.push_back(&progress);
  EarlyAbandonment abandon(best_cost, settings.abandon_after, settings.abandon_margin);
  if (std::isfinite(best_cost) && settings.abandon_after > 0) solver.callbacks.push_back(&abandon);
  ceres::Solve(solver, &problem, &run->summary);
  return run;
}

std::vector<double> StartSolver::PhysicalValues(const Run& run) const {
  std::vector<double> v;
  for (size_t i = 0; i < P_; ++i)
    v.push_back(spec_.physical[i].free ? FromSolver(params_[i], run.physical[i])
                                       : spec_.physical[i].value);
  return v;
}

std::vector<LogFit> StartSolver::ScoreLogs(const Run& run,
                                           const std::vector<InitialStateKind>& kind,
                                           std::vector<std::vector<double>>* predictions) const {
  const RunScores& scores = Scored(run, kind);
  if (predictions) *predictions = scores.predictions;
  return scores.fits;
}

const RunScores& StartSolver::Scored(const Run& run,
                                     const std::vector<InitialStateKind>& kind) const {
  const RunScores* kept = run.scores.get();
  if (kept && kept->kinds == kind && kept->physical == run.physical &&
      kept->nuisance == run.nuisance &&
      kept->stability_fraction == model_options_.stability_fraction &&
      kept->max_substeps == model_options_.max_substeps)
    return *kept;
  run.scores.reset();  // its predictions are not needed while the new ones are made
  auto scores = std::make_unique<RunScores>();
  scores->kinds = kind;
  scores->stability_fraction = model_options_.stability_fraction;
  scores->max_substeps = model_options_.max_substeps;
  scores->physical = run.physical;
  scores->nuisance = run.nuisance;
  std::vector<std::vector<double>>* predictions = &scores->predictions;
  std::vector<LogFit>& fits = scores->fits;
  const std::vector<double> values = PhysicalValues(run);
  for (size_t l = 0; l < logs_.size(); ++l) {
    const std::vector<double> si = NuisanceSI(run, l);
    std::vector<double> prediction =
        PredictOutput(model_, values, logs_[l], si, kind[l], model_options_, &(*full_.inputs)[l]);
    // Samples the cost did not fit: skipped, or (a window with a delay) output from before
    // the log's first input.
    size_t skip = options_.skip_samples;
    while (skip < logs_[l].size() &&
           DelayedSampleWeight(logs_[l].t_s, logs_[l].t_s[skip] - si[kDelay], kind[l]) < 1.0)
      ++skip;
    LogFit fit = ScoreFit(logs_[l], prediction, skip);
    std::vector<double> residual;
    for (size_t i = skip; i < logs_[l].size(); ++i)
      residual.push_back(logs_[l].y_m[i] - prediction[i]);
    fit.fitted_samples = residual.size();
    fit.noise_m = EstimateNoise_m(residual);
    fit.noise_model = FitNoiseModel(residual, 1.0 / logs_[l].MedianInterval_s());
    fit.residual_lag1 = LagOneCorrelation(residual);
    fit.sample_interval_s = logs_[l].MedianInterval_s();
    fit.offset_m = si[kOffset];
    fit.drift_m_per_s = si[kDrift];
    fit.delay_s = si[kDelay];
    fit.initial_state = kind[l];
    // States the kind does not use are null in the output, not a misleading 0.
    for (size_t i = kNuisanceBase; i < Q_; ++i)
      fit.state0.push_back(
          spec_.NuisanceFree(i, kind[l]) || spec_.nuisance[i].HasValue() ? si[i] : std::nan(""));
    fits.push_back(fit);
    predictions->push_back(std::move(prediction));
  }
  run.scores = std::move(scores);
  return *run.scores;
}

std::vector<FreeCoordinate> StartSolver::FreeCoordinates(
    const Run& run, const std::vector<InitialStateKind>& kind) const {
  const std::vector<double> values = PhysicalValues(run);
  std::vector<FreeCoordinate> free;
  for (size_t i = 0; i < P_; ++i)
    if (spec_.physical[i].free)
      free.push_back({run.physical.data(), static_cast<int>(i), params_[i].name, values[i],
                      params_[i].positive, params_[i].scale});
  const std::vector<std::string> names = spec_.NuisanceNames();
  for (size_t l = 0; l < logs_.size(); ++l)
    for (size_t i = 0; i < Q_; ++i)
      if (spec_.NuisanceFree(i, kind[l]))
        free.push_back({run.nuisance[l].data(), static_cast<int>(i),
                        names[i] + "[" + std::to_string(l) + "]",
                        run.nuisance[l][i] * NuisanceUnit(i), false, NuisanceUnit(i)});
  return free;
}

std::vector<double> StartSolver::Draw(std::mt19937_64& rng, double max_pole_rad_per_s,
                                      const std::vector<double>& centre) {
  std::vector<double> v = centre;
  for (int attempt = 0; attempt < 20; ++attempt) {
    v = centre;
    const double spread = std::log(options_.multistart_spread);
    for (size_t i = 0; i < P_; ++i) {
      if (!spec_.physical[i].free) continue;
      if (params_[i].positive)
        v[i] *= std::exp(unit_(rng) * spread * params_[i].start_spread);
      else
        v[i] += unit_(rng) * std::abs(v[i]);
      v[i] = std::clamp(v[i], spec_.physical[i].lower, spec_.physical[i].upper);
    }
    if (model_.FastestPole_rad_per_s(v) <= max_pole_rad_per_s) break;
  }
  return v;
}

}  // namespace pzt::identify::detail

#include "pzt/identify/identify.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <memory>
#include <optional>
#include <ostream>
#include <random>
#include <sstream>

#include <ceres/ceres.h>

#include "pzt/core/errors.hpp"
#include "pzt/identify/log_cost.hpp"
#include "pzt/identify/model_cost.hpp"
#include "pzt/identify/profile_intervals.hpp"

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

// The free coordinates' current solver values, and where run keeps coordinate f.
std::vector<double> Coordinates(const std::vector<FreeCoordinate>& free) {
  std::vector<double> x;
  for (const FreeCoordinate& f : free) x.push_back(f.block[f.index]);
  return x;
}
double* Slot(Run& run, const FreeCoordinate& f) {
  if (f.block == run.physical.data()) return &run.physical[f.index];
  for (std::vector<double>& block : run.nuisance)
    if (f.block == block.data()) return &block[f.index];
  throw std::logic_error("Slot: a coordinate outside the run's blocks");
}

// The cost of run's problem at solver coordinates x of the free ones (+inf where it cannot be
// evaluated); run's values are left as they were.
double CostAt(Run& run, const std::vector<FreeCoordinate>& free, const std::vector<double>& x) {
  const std::vector<double> saved = Coordinates(free);
  for (size_t j = 0; j < free.size(); ++j) *Slot(run, free[j]) = x[j];
  double cost = INFINITY;
  const bool ok =
      run.problem->Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
  for (size_t j = 0; j < free.size(); ++j) *Slot(run, free[j]) = saved[j];
  return ok && std::isfinite(cost) ? cost : INFINITY;
}

// What the profiling changed, in the uncertainty's message and the diagnostics' warnings.
void ReportProfile(const ProfileReport& profile, IdentifyResult* result) {
  auto joined = [](const std::vector<std::string>& names) {
    std::string s;
    for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
    return s;
  };
  if (!profile.profiled.empty())
    result->uncertainty.message += "; the ends of " + joined(profile.profiled) +
                                   " are the profile likelihood's (the cost is not quadratic "
                                   "out to the Jacobian's ends)";
  std::vector<std::string>& warnings = result->diagnostics.warnings;
  if (!profile.unbounded.empty())
    warnings.push_back("the logs do not bound " + joined(profile.unbounded) +
                       " on one side: the profile likelihood stays below its 95 % level out to "
                       "30 standard errors, so the interval is open there (an infinite end)");
  if (!profile.lower_cost_along.empty()) {
    std::ostringstream w;
    w.precision(4);
    w << "holding " << profile.lower_cost_along
      << " away from its estimate and refitting the rest reached a lower cost ("
      << profile.lower_cost << " against " << result->final_cost
      << " um^2): the fit is not the least-cost one, another minimum lies along "
      << profile.lower_cost_along << ", and neither the estimates nor the intervals are to be "
      << "trusted, so the intervals are withheld (try --multistart)";
    warnings.push_back(w.str());
    // Intervals around a point that is not a minimum of the cost would claim what it cannot.
    Uncertainty& u = result->uncertainty;
    u.withheld = true;
    u.message = "withheld: the profile likelihood found a lower cost along " +
                profile.lower_cost_along +
                " (the fit is not the least-cost one), so intervals that assume the minimum "
                "global would claim what the fit does not know; the conditional ones (" +
                u.message + ") are kept apart";
  }
}

// The first search's fit kept after a second search: its intervals were not profiled.
void NoteUnprofiled(IdentifyResult* result) {
  if (result->uncertainty.Reported())
    result->uncertainty.message +=
        "; the Jacobian's ends throughout (this first search's fit was kept after a second "
        "search, and its intervals were not checked against the profile likelihood)";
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

// Full fits after the screening of starts: the best screened starts of the chosen initial-state
// kind (the second often lies in another basin when the first is a local minimum).
constexpr size_t kScreenedFits = 2;
// The screening: iterations per start. (Successive halving, 3 iterations for every start and 5
// more for the 3 best of each initial-state kind, is 1.7x cheaper on the thesis triangle but
// lost two cases of the generated-truth suite, 20 and 47, to delay-pole minima.)
constexpr int kScreeningIterations = 8;
// The default start's fit before the search: iterations at most (the thesis triangle and the
// PI log converge in 10 and 8; a start that needs more is rarely in the right basin).
constexpr int kProbeIterations = 30;
// The escalation after a fit that does not explain the log: at most this many further full
// fits from the screening's reserve, each abandoned after this many iterations when it heads
// for no better minimum.
constexpr size_t kEscalationFits = 4;
constexpr int kEscalationPatience = 6;
constexpr int kEscalationIterations = 60;
// RK4 step of the screening times the fastest pole.
constexpr double kScreeningStability = 2.0;
// Step refinement of the best fit: the most halvings of the RK4 step, and the evaluation error
// allowed, in noise / sqrt(fitted samples) (a parameter's standard error is of that order).
constexpr int kMaxStepHalvings = 3;
constexpr double kStepErrorAllowance = 1.0;
// A profiling refit (one parameter held, the rest from a point near their minimum): iterations.
constexpr int kProfileIterations = 25;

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

namespace {

// Whether Identify runs a second global search after the first one's result (docs/identify.md,
// "Global search"): windows cut from a longer run have the most local minima (the estimated
// first state trades off against the parameters), so when the fit of one still does not leave
// white noise, the search runs again with twice the draws from another seed, with the state
// estimated. Without a global search the first time (every parameter given, none free, or the
// default start's fit white) the second would repeat the same fit.
bool SecondSearchFollows(const IdentifyOptions& options, const IdentifyResult& first) {
  const bool windows = std::all_of(first.logs.begin(), first.logs.end(), [](const LogFit& f) {
    return f.initial_state == InitialStateKind::kEstimate;
  });
  const bool may_estimate = options.initial_state == InitialStateChoice::kAuto ||
                            options.initial_state == InitialStateChoice::kEstimate;
  return options.screening_starts > 0 && first.screened > 0 && windows && may_estimate &&
         !ResidualIsWhiteNoise(first.logs);
}

// One global search and fit (Identify without the second search). second: this is the second
// search; the first profiles its intervals only when no second search follows.
IdentifyResult SearchAndFit(const std::vector<StageLog>& logs, const ParameterSpec& spec,
                            const IdentifyOptions& options, bool second) {
  spec.Validate();
  options.Validate();
  if (logs.empty()) throw InvalidArgument("Identify: no logs to fit");
  for (const StageLog& log : logs) CheckStageLog(log, 3);
  const Clock::time_point t_start = Clock::now();
  const Model& model = *spec.model;
  const std::vector<ParameterInfo>& params = model.Parameters();
  const size_t P = params.size(), Q = spec.nuisance.size();
  // The model evaluated as the fit needs it: with the derivatives of the free parameters.
  ModelOptions model_options = options.model;
  model_options.free_parameters.clear();
  for (const ParameterSetting& s : spec.physical) model_options.free_parameters.push_back(s.free);

  IdentifyResult result;
  result.model = spec.model;
  std::vector<InitialStateKind> kinds;
  std::vector<std::string> reasons(logs.size());
  for (size_t l = 0; l < logs.size(); ++l)
    kinds.push_back(ChooseInitialState(logs[l], options.initial_state, &reasons[l]));

  std::vector<bool> given(P);
  std::vector<double> values(P);
  for (size_t i = 0; i < P; ++i) {
    given[i] = spec.physical[i].HasValue();
    values[i] = given[i] ? spec.physical[i].value : params[i].default_value;
  }
  std::vector<double> start_values =
      model.DefaultStart(logs, given, values, kinds.front(), model_options);
  for (size_t i = 0; i < P; ++i)
    start_values[i] = std::clamp(start_values[i], spec.physical[i].lower, spec.physical[i].upper);
  const auto loss = MakeLoss(options);
  const bool with_delay = spec.nuisance[kDelay].free;

  // The logs a start is solved on: the logs themselves, or every stride-th sample of them for
  // the screening of starts (docs/identify.md, "Global search").
  struct LogSet {
    std::vector<StageLog> logs;
    std::vector<SampledSignal> inputs;
    size_t skip = 0;
    ModelOptions model;
  };
  auto make_set = [&](size_t stride, double fraction) {
    LogSet set;
    set.model = model_options;
    for (const StageLog& log : logs) {
      StageLog d;
      d.file = log.file;
      const size_t end =
          std::max<size_t>(std::min<size_t>(log.size(), 16 * stride),
                           static_cast<size_t>(std::ceil(fraction * double(log.size()))));
      for (size_t i = 0; i < end; i += stride) {
        d.t_s.push_back(log.t_s[i]);
        d.u_V.push_back(log.u_V[i]);
        d.y_m.push_back(log.y_m[i]);
      }
      set.logs.push_back(std::move(d));
    }
    set.inputs.reserve(set.logs.size());
    for (const StageLog& log : set.logs) set.inputs.emplace_back(log.t_s, log.u_V, log.file);
    set.skip = (options.skip_samples + stride - 1) / stride;
    return set;
  };
  const LogSet full = make_set(1, 1.0);
  std::deque<LogSet> refined_sets;  // the step refinement's (they outlive the runs on them)

  // Nuisance values in solver units: given ones as given, the offset at the mean residual of
  // the start model, the rest 0 (an estimated x0, v0 enter the response linearly).
  auto nuisance_start = [&](const std::vector<InitialStateKind>& kind,
                            const std::vector<double>& physical) {
    std::vector<std::vector<double>> starts;
    for (size_t l = 0; l < logs.size(); ++l) {
      std::vector<double> v(Q, 0.0);
      for (size_t i = 0; i < Q; ++i)
        if (spec.nuisance[i].HasValue()) v[i] = spec.nuisance[i].value;
      if (!spec.nuisance[kOffset].HasValue()) {
        std::vector<double> zero = v;
        zero[kOffset] = 0.0;
        std::vector<double> x;
        try {
          x = PredictOutput(model, physical, logs[l], zero, kind[l], model_options);
        } catch (const InvalidArgument&) {
          x.assign(logs[l].size(), 0.0);  // the solver reports a start it cannot evaluate
        }
        for (size_t i = options.skip_samples; i < x.size(); ++i)
          v[kOffset] += (logs[l].y_m[i] - x[i]) / double(x.size() - options.skip_samples);
      }
      for (size_t i = 0; i < Q; ++i)
        v[i] = std::clamp(v[i], spec.nuisance[i].lower, spec.nuisance[i].upper) /
               NuisanceUnit(model, i);
      starts.push_back(v);
    }
    return starts;
  };

  struct Settings {
    int max_iterations;
    double function_tolerance;
    int abandon_after;
    double abandon_margin = 1.5;  // EarlyAbandonment's margin over the cost to beat
  };
  const Settings full_settings{options.max_iterations, options.function_tolerance,
                               options.abandon_after_iterations};
  // physical: values; nuisance: solver units. best_cost: the best final cost of the earlier
  // starts (infinity for the first).
  auto solve = [&](const LogSet& set, const std::vector<InitialStateKind>& kind,
                   const std::vector<double>& start_physical,
                   const std::vector<std::vector<double>>& nuisance, const Settings& settings,
                   int index, int starts, double best_cost, int held = -1) {
    auto run = std::make_unique<Run>();
    for (size_t i = 0; i < P; ++i) run->physical.push_back(ToSolver(params[i], start_physical[i]));
    run->nuisance = nuisance;
    ceres::Problem::Options problem_options;
    run->problem = std::make_unique<ceres::Problem>(problem_options);
    ceres::Problem& problem = *run->problem;
    for (size_t l = 0; l < set.logs.size(); ++l) {
      LogCostSpec cost_spec{
          &set.inputs[l], &set.logs[l].y_m, SimulationInput{&set.inputs[l], kind[l], &set.model},
          with_delay,     set.skip,         model_options.free_parameters};
      for (size_t i = kNuisanceBase; i < Q; ++i)
        cost_spec.differentiated.push_back(spec.NuisanceFree(i, kind[l]));
      ceres::CostFunction* cost = model.MakeCost(cost_spec);
      if (loss) cost = new PerSampleLoss(cost, loss);
      problem.AddResidualBlock(cost, nullptr, run->physical.data(), run->nuisance[l].data());
    }
    Constrain(
        problem, run->physical, spec.physical,
        [&](int i) { return spec.physical[i].free && i != held; },
        [&](int i, double v) { return ToSolver(params[i], v); });
    for (size_t l = 0; l < set.logs.size(); ++l)
      Constrain(
          problem, run->nuisance[l], spec.nuisance,
          [&](int i) { return spec.NuisanceFree(i, kind[l]); },
          [&](int i, double v) { return v / NuisanceUnit(model, i); });
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_QR;
    solver.max_num_iterations = settings.max_iterations;
    solver.function_tolerance = settings.function_tolerance;
    solver.parameter_tolerance = options.parameter_tolerance;
    solver.gradient_tolerance = options.gradient_tolerance;
    solver.num_threads = options.threads;
    solver.logging_type = ceres::SILENT;
    ProgressPrinter progress(options, t_start, index, starts);
    solver.callbacks.push_back(&progress);
    EarlyAbandonment abandon(best_cost, settings.abandon_after, settings.abandon_margin);
    if (std::isfinite(best_cost) && settings.abandon_after > 0)
      solver.callbacks.push_back(&abandon);
    ceres::Solve(solver, &problem, &run->summary);
    return run;
  };
  auto physical_values = [&](const Run& run) {
    std::vector<double> v;
    for (size_t i = 0; i < P; ++i)  // fixed values exactly as given, not through exp(log(v))
      v.push_back(spec.physical[i].free ? FromSolver(params[i], run.physical[i])
                                        : spec.physical[i].value);
    return v;
  };

  double nyquist_rad_per_s = INFINITY;
  for (const StageLog& log : logs)
    nyquist_rad_per_s = std::min(nyquist_rad_per_s, M_PI / log.MedianInterval_s());
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  // A start drawn around the default one. A draw whose fastest pole is beyond the samples'
  // Nyquist frequency is drawn again (up to 20 times): the log cannot resolve such a start,
  // and simulating it costs many steps.
  auto draw = [&](std::mt19937_64& rng, double max_pole_rad_per_s,
                  const std::vector<double>& centre) {
    std::vector<double> v = centre;
    for (int attempt = 0; attempt < 20; ++attempt) {
      v = centre;
      const double spread = std::log(options.multistart_spread);
      for (size_t i = 0; i < P; ++i) {
        if (!spec.physical[i].free) continue;
        if (params[i].positive)
          v[i] *= std::exp(unit(rng) * spread * params[i].start_spread);
        else
          v[i] += unit(rng) * std::abs(v[i]);
        v[i] = std::clamp(v[i], spec.physical[i].lower, spec.physical[i].upper);
      }
      if (model.FastestPole_rad_per_s(v) <= max_pole_rad_per_s) break;
    }
    return v;
  };

  // The full fits' starts: physical values, nuisance in solver units, initial-state kinds.
  struct Start {
    std::vector<double> physical;
    std::vector<std::vector<double>> nuisance;
    std::vector<InitialStateKind> kinds;
  };
  // Per log, the fit's statistics at the run's solution (score_logs), and whether they leave
  // white noise (white).
  const std::vector<std::string> nuisance_names = spec.NuisanceNames();
  auto score_logs = [&](const Run& run, const std::vector<InitialStateKind>& kind) {
    const std::vector<double> values = physical_values(run);
    std::vector<LogFit> fits;
    for (size_t l = 0; l < logs.size(); ++l) {
      std::vector<double> si(Q);
      for (size_t i = 0; i < Q; ++i) si[i] = run.nuisance[l][i] * NuisanceUnit(model, i);
      const std::vector<double> prediction =
          PredictOutput(model, values, logs[l], si, kind[l], model_options);
      // Samples the cost did not fit: skipped, or (a window with a delay) output from before
      // the log's first input.
      size_t skip = options.skip_samples;
      while (skip < logs[l].size() &&
             DelayedSampleWeight(logs[l].t_s, logs[l].t_s[skip] - si[kDelay], kind[l]) < 1.0)
        ++skip;
      LogFit fit = ScoreFit(logs[l], prediction, skip);
      std::vector<double> residual;
      for (size_t i = skip; i < logs[l].size(); ++i)
        residual.push_back(logs[l].y_m[i] - prediction[i]);
      fit.fitted_samples = residual.size();
      fit.noise_m = EstimateNoise_m(residual);
      fit.residual_lag1 = LagOneCorrelation(residual);
      fit.sample_interval_s = logs[l].MedianInterval_s();
      fit.offset_m = si[kOffset];
      fit.drift_m_per_s = si[kDrift];
      fit.delay_s = si[kDelay];
      fit.initial_state = kind[l];
      fit.initial_state_reason = reasons[l];
      // States the kind does not use are null in the output, not a misleading 0.
      for (size_t i = kNuisanceBase; i < Q; ++i)
        fit.state0.push_back(
            spec.NuisanceFree(i, kind[l]) || spec.nuisance[i].HasValue() ? si[i] : std::nan(""));
      fits.push_back(fit);
    }
    return fits;
  };
  // Whether the run leaves white noise at the noise level (ResidualIsWhiteNoise): nothing left
  // for another start to find.
  auto white = [&](const Run& run, const std::vector<InitialStateKind>& kind) {
    try {
      return ResidualIsWhiteNoise(score_logs(run, kind));
    } catch (const InvalidArgument&) {
      return false;
    }
  };

  std::unique_ptr<Run> best;
  std::vector<InitialStateKind> best_kinds;
  // Estimating the state at the first sample always fits at least as well, so such a run
  // replaces one of another kind only when its cost is clearly lower (as in the screening).
  auto cost_to_beat = [&](const std::vector<InitialStateKind>& kind) {
    if (!best) return double(INFINITY);
    const bool estimates = kind.front() == InitialStateKind::kEstimate;
    const bool best_estimates = best_kinds.front() == InitialStateKind::kEstimate;
    const double factor = estimates == best_estimates ? 1.0 : estimates ? 0.64 : 1.0 / 0.64;
    return factor * best->summary.final_cost;
  };
  int starts = 0;
  // Solves a start fully and keeps it if it beats the best.
  auto fit_start = [&](const Start& start, int s, const Settings& settings) {
    std::unique_ptr<Run> run = solve(full, start.kinds, start.physical, start.nuisance, settings, s,
                                     starts, cost_to_beat(start.kinds));
    result.total_iterations += static_cast<int>(run->summary.iterations.size()) - 1;
    if (run->usable() && run->summary.final_cost < cost_to_beat(start.kinds)) {
      best = std::move(run);
      best_kinds = start.kinds;
      result.best_start = s;
    }
  };
  std::vector<Start> full_starts;
  std::vector<Start> reserve;  // screened starts without a full fit, best first
  const bool any_free = std::any_of(spec.physical.begin(), spec.physical.end(),
                                    [](const ParameterSetting& s) { return s.free; });
  const bool all_given = std::all_of(given.begin(), given.end(), [](bool g) { return g; });
  // The default start is fitted first whenever a global search could follow (at most
  // kProbeIterations): a fit whose residual is white noise at the noise level leaves nothing
  // for another start to find (ResidualIsWhiteNoise), so the search is skipped. A converged fit
  // that is not white stays one of the full fits when the search keeps the initial-state kind
  // (the search does not fit the default start again); any other is dropped, and the search
  // runs as without it.
  const bool searchable = options.screening_starts > 0 && any_free && !all_given;
  bool probe_kept = false;
  std::unique_ptr<Run> dropped_probe;  // the answer still when no start of the search is usable
  std::vector<InitialStateKind> dropped_probe_kinds;
  if (searchable) {
    const Settings probe{std::min(options.max_iterations, kProbeIterations),
                         options.function_tolerance, 0};
    starts = 1;
    fit_start({start_values, nuisance_start(kinds, start_values), kinds}, 0, probe);
    std::vector<LogFit> fits;
    try {
      if (best) fits = score_logs(*best, best_kinds);
    } catch (const InvalidArgument&) {
      fits.clear();
    }
    const bool converged = best && best->summary.termination_type == ceres::CONVERGENCE;
    if (!options.always_search && !fits.empty() && ResidualIsWhiteNoise(fits)) {
      result.search_skipped = true;
      for (size_t l = 0; l < logs.size(); ++l) {
        std::ostringstream why;
        why.precision(3);
        why << "; no global search: the default start's fit leaves a residual like white noise "
               "(RMSE "
            << RmseOverNoise(fits) << " x the noise estimated from it, lag-1 correlation "
            << fits[l].residual_lag1 << ")";
        reasons[l] += why.str();
      }
      if (!converged) {  // white within the probe's iterations: polished to convergence
        ++starts;
        fit_start({physical_values(*best), best->nuisance, best_kinds}, 1, full_settings);
      }
    } else if (converged) {
      probe_kept = true;
    } else {
      dropped_probe = std::move(best);
      dropped_probe_kinds = best_kinds;
      result.best_start = -1;
    }
  }
  if (searchable && !result.search_skipped) {
    // Global search: the default start and screening_starts draws, each solved briefly on a
    // decimated copy of the logs (at most ~2000 samples each); under auto, every one of them
    // again with the state at the first sample estimated. The best kind, then its best
    // kScreenedFits starts get the full fit.
    size_t longest = 0;
    for (const StageLog& log : logs) longest = std::max(longest, log.size());
    const size_t stride = std::max<size_t>(1, longest / 2000);
    LogSet coarse = make_set(stride, 1.0);
    // Screening ranks basins and needs no accuracy: RK4 steps up to kScreeningStability /
    // |fastest pole| (stable to 2.78) take a quarter of the steps where a fast pole, not the
    // sample rate, sets the step (the PI log: 800 rad/s at 200 Hz).
    coarse.model.stability_fraction =
        std::max(coarse.model.stability_fraction, kScreeningStability);
    const Settings screen_settings{kScreeningIterations, 1e-5, 0};
    std::mt19937_64 rng(options.seed ^ 0x5ca1ab1e5eedull);
    std::vector<std::vector<double>> candidates = {start_values};
    // Under auto, a log may also be a window cut from a longer run: the default start for a
    // log whose first state is unknown joins the candidates, with half as many draws around it
    // as around the first.
    std::vector<std::vector<double>> centres = {start_values};
    size_t window_candidate = 0;  // the window's default start among the candidates (0: none)
    if (options.initial_state == InitialStateChoice::kAuto &&
        kinds.front() != InitialStateKind::kEstimate) {
      std::vector<double> window_start =
          model.DefaultStart(logs, given, values, InitialStateKind::kEstimate, model_options);
      for (size_t i = 0; i < P; ++i)
        window_start[i] =
            std::clamp(window_start[i], spec.physical[i].lower, spec.physical[i].upper);
      if (window_start != start_values) {
        window_candidate = candidates.size();
        candidates.push_back(window_start);
        centres.push_back(window_start);
      }
    }
    for (size_t c = 0; c < centres.size(); ++c)
      for (int s = 0; s < (c == 0 ? options.screening_starts : options.screening_starts / 2); ++s)
        candidates.push_back(draw(rng, nyquist_rad_per_s / double(stride), centres[c]));
    std::vector<std::vector<InitialStateKind>> kind_sets = {kinds};
    if (options.initial_state == InitialStateChoice::kAuto)
      kind_sets.push_back(std::vector<InitialStateKind>(logs.size(), InitialStateKind::kEstimate));
    struct Screened {
      double cost;
      size_t kind_set, candidate;
      Start start;
    };
    std::vector<Screened> screened;
    std::vector<double> best_of_set(kind_sets.size(), INFINITY);
    auto screen = [&](size_t k, size_t c, const std::vector<std::vector<double>>& nuisance) {
      const auto run = solve(coarse, kind_sets[k], candidates[c], nuisance, screen_settings, int(c),
                             int(candidates.size()), INFINITY);
      result.screening_iterations += static_cast<int>(run->summary.iterations.size()) - 1;
      ++result.screened;
      if (!run->usable()) return;
      screened.push_back(
          {run->summary.final_cost, k, c, {physical_values(*run), run->nuisance, kind_sets[k]}});
      best_of_set[k] = std::min(best_of_set[k], run->summary.final_cost);
    };
    // A free delay trades off against the fast pole (a local minimum in m/k from a start at
    // delay 0), so the draws also start the delay at 0-4 sample intervals.
    std::vector<std::vector<std::vector<double>>> nuisance(candidates.size(),
                                                           nuisance_start(kinds, start_values));
    std::uniform_real_distribution<double> samples(0.0, 4.0);
    for (size_t c = 1; c < candidates.size() && with_delay && !spec.nuisance[kDelay].HasValue();
         ++c)
      for (size_t l = 0; l < logs.size(); ++l)
        nuisance[c][l][kDelay] = samples(rng) * logs[l].MedianInterval_s() / kNuisanceUnit[kDelay];
    for (size_t c = 0; c < candidates.size(); ++c) screen(0, c, nuisance[c]);
    if (kind_sets.size() > 1) {
      const auto estimated_start =
          nuisance_start(kind_sets[1], start_values);  // simulates every log once
      for (size_t c = 0; c < candidates.size(); ++c) {
        auto estimated = estimated_start;
        for (size_t l = 0; l < logs.size(); ++l) estimated[l][kDelay] = nuisance[c][l][kDelay];
        screen(1, c, estimated);
      }
    }
    // Estimating the state at the first sample always fits at least as well; it is chosen
    // only when it explains the log clearly better (RMSE lower by a fifth), as for a window cut
    // mid-motion from a longer run.
    size_t chosen = 0;
    if (kind_sets.size() > 1 && best_of_set[1] < 0.64 * best_of_set[0]) {
      chosen = 1;
      kinds = kind_sets[1];
      if (probe_kept) {  // the search chose the other kind: the probe is only the fallback
        dropped_probe = std::move(best);
        dropped_probe_kinds = best_kinds;
        result.best_start = -1;
        probe_kept = false;
      }
    }
    if (kind_sets.size() > 1) {
      std::ostringstream why;
      why.precision(3);
      why << "; the screening fits with the state at the first sample estimated reach "
          << std::sqrt(best_of_set[1] / best_of_set[0]) << " times the RMSE of "
          << InitialStateKindName(kind_sets[0].front())
          << (chosen ? ", so it is estimated (a window cut from a longer run)"
                     : ", no clear gain, so it is not estimated");
      for (size_t l = 0; l < logs.size(); ++l) reasons[l] += why.str();
    }
    std::stable_sort(screened.begin(), screened.end(),
                     [](const Screened& a, const Screened& b) { return a.cost < b.cost; });
    size_t chosen_fits = 0;
    bool window_fitted = false;
    for (const Screened& s : screened) {
      const bool full_fit = s.kind_set == chosen && chosen_fits < kScreenedFits;
      chosen_fits += full_fit;
      if (probe_kept && s.kind_set == 0 && s.candidate == 0) continue;  // fitted already
      window_fitted |= full_fit && s.kind_set == 1 && s.candidate == window_candidate;
      (full_fit ? full_starts : reserve).push_back(s.start);
    }
    // A window's default start gets its full fit as the log's default start does, unless its
    // screened copy already has one (that copy, 8 iterations on the decimated log, may rank
    // below a local minimum's: seed 2's case 44, whose second search found the right fit from
    // the start itself).
    if (chosen == 1 && window_candidate > 0 && !window_fitted)
      full_starts.push_back({candidates[window_candidate],
                             nuisance_start(kind_sets[1], candidates[window_candidate]),
                             kind_sets[1]});
  }
  // Nothing else to fit: the default start, or the dropped probe carried on from where it stopped.
  if (full_starts.empty() && !best)
    full_starts.push_back(
        dropped_probe
            ? Start{physical_values(*dropped_probe), dropped_probe->nuisance, dropped_probe_kinds}
            : Start{start_values, nuisance_start(kinds, start_values), kinds});
  // Explicit multi-start: further full fits from draws around the default start.
  std::mt19937_64 rng(options.seed);
  for (int s = 0; s < options.multistart; ++s)
    full_starts.push_back(
        {draw(rng, nyquist_rad_per_s, start_values), nuisance_start(kinds, start_values), kinds});

  const int fitted = starts;
  starts += static_cast<int>(full_starts.size());
  for (size_t s = 0; s < full_starts.size(); ++s)
    fit_start(full_starts[s], fitted + static_cast<int>(s), full_settings);
  // Full fits of next(i), i < count (a start, or none), until one becomes the best and leaves
  // white noise; returns how many ran.
  auto fit_until_explained = [&](size_t count, const Settings& settings, auto next) {
    int ran = 0;
    for (size_t i = 0; i < count; ++i) {
      const std::optional<Start> start = next(i);
      if (!start) continue;
      ++ran;
      fit_start(*start, starts++, settings);
      if (result.best_start == starts - 1 && white(*best, best_kinds)) break;
    }
    return ran;
  };
  // Escalation (docs/identify.md, "Global search"): a best fit that does not leave white noise is
  // a local minimum or a model that does not describe the log; no usable fit at all means the
  // full log cannot simulate the best screened starts' fastest poles (the screening's longer RK4
  // steps allowed them). The next screened starts, of either initial-state kind, then get full
  // fits too (abandoned when they head for no better minimum), until one leaves white noise or
  // kEscalationFits more have run.
  if (!reserve.empty() && (!best || !white(*best, best_kinds))) {
    const Settings escalation{
        std::min(options.max_iterations, kEscalationIterations), options.function_tolerance,
        options.abandon_after_iterations > 0 ? options.abandon_after_iterations
                                             : kEscalationPatience,
        1.0};
    result.escalated =
        fit_until_explained(std::min(reserve.size(), kEscalationFits), escalation,
                            [&](size_t i) { return std::optional<Start>(reserve[i]); });
  }
  // Re-gridding (docs/identify.md, "Global search"): a window whose best fit does not leave white
  // noise has often found one part of the model (the mechanics, or the loop) and not the other.
  // The default start's grid then runs again for each of the model's start groups, with the
  // other groups held at the best fit's values, and each start it finds gets a full fit.
  const bool windows = std::all_of(best_kinds.begin(), best_kinds.end(), [](InitialStateKind k) {
    return k == InitialStateKind::kEstimate;
  });
  if (best && windows && any_free && !all_given && !white(*best, best_kinds)) {
    const std::vector<double> local = physical_values(*best);
    const std::vector<std::vector<std::string>> groups = model.StartGroups();
    result.regridded =
        fit_until_explained(groups.size(), full_settings, [&](size_t g) -> std::optional<Start> {
          std::vector<bool> held = given;
          std::vector<double> at = values;
          for (size_t i = 0; i < P; ++i)
            if (spec.physical[i].free &&
                std::find(groups[g].begin(), groups[g].end(), params[i].name) == groups[g].end()) {
              held[i] = true;
              at[i] = local[i];
            }
          std::vector<double> start;
          try {
            start = model.DefaultStart(logs, held, at, best_kinds.front(), model_options);
          } catch (const InvalidArgument&) {
            return std::nullopt;  // no grid point simulates the log: nothing to restart from
          }
          for (size_t i = 0; i < P; ++i)
            start[i] = std::clamp(start[i], spec.physical[i].lower, spec.physical[i].upper);
          return Start{start, nuisance_start(best_kinds, start), best_kinds};
        });
  }
  result.starts = starts;
  if (!best && dropped_probe) {
    best = std::move(dropped_probe);
    best_kinds = dropped_probe_kinds;
    result.best_start = 0;
  }
  if (!best)
    throw InvalidArgument(
        "identify: no start gave a usable fit (the model diverged or could not be evaluated "
        "at every start); give start values with --start or --spec, or bounds");
  if (best_kinds != kinds) {
    for (size_t l = 0; l < logs.size(); ++l)
      reasons[l] += "; the full fits reached a clearly lower cost with " +
                    InitialStateKindName(best_kinds[l]) + ", which is used";
    kinds = best_kinds;
  }

  // Step refinement (docs/identify.md, "Integration steps"): the RK4 step follows the fastest
  // pole, not the input, so an input that changes fast within a step leaves an evaluation error.
  // Unlike noise it is systematic: an error of a tenth of the noise can move parameters by
  // several of their standard errors. While halving the step moves the best fit's prediction by
  // more than its allowance, the fit is polished with the halved step.
  const LogSet* best_set = &full;
  for (int halving = 0; halving < kMaxStepHalvings; ++halving) {
    ModelOptions finer = model_options;
    finer.stability_fraction /= 2.0;
    finer.max_substeps *= 2;
    const std::vector<double> fitted = physical_values(*best);
    double worst = 0.0;  // of the logs: the step's error over its allowance
    try {
      const std::vector<LogFit> fits = score_logs(*best, kinds);
      for (size_t l = 0; l < logs.size(); ++l) {
        std::vector<double> si(Q);
        for (size_t i = 0; i < Q; ++i) si[i] = best->nuisance[l][i] * NuisanceUnit(model, i);
        const std::vector<double> a =
            PredictOutput(model, fitted, logs[l], si, kinds[l], model_options);
        const std::vector<double> b = PredictOutput(model, fitted, logs[l], si, kinds[l], finer);
        const size_t skip = logs[l].size() - fits[l].fitted_samples;
        double sum = 0.0;
        for (size_t i = skip; i < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
        const double error_m = std::sqrt(sum / double(a.size() - skip));
        const double allowance_m =
            kStepErrorAllowance * fits[l].noise_m / std::sqrt(double(fits[l].fitted_samples));
        // A noise-free log (allowance 0) has no noise to compare with: any error is too much.
        worst = std::max(worst, allowance_m > 0 ? error_m / allowance_m
                                : error_m > 0   ? double(INFINITY)
                                                : 0.0);
      }
    } catch (const InvalidArgument&) {
      break;  // the finer steps cannot simulate the fit: keep the steps it was fitted with
    }
    if (worst <= 1.0) break;
    refined_sets.push_back(make_set(1, 1.0));
    refined_sets.back().model = finer;
    // A polish, not a start: it counts in total_iterations, not in starts.
    std::unique_ptr<Run> polished = solve(refined_sets.back(), kinds, fitted, best->nuisance,
                                          full_settings, starts - 1, starts, INFINITY);
    result.total_iterations += static_cast<int>(polished->summary.iterations.size()) - 1;
    if (!polished->usable()) break;
    best = std::move(polished);
    best_set = &refined_sets.back();
    model_options = finer;
    ++result.step_halvings;
  }
  result.model_options = model_options;

  result.values = physical_values(*best);
  std::vector<FreeCoordinate> free;
  for (size_t i = 0; i < P; ++i) {
    const std::string& name = params[i].name;
    (spec.physical[i].free ? result.free : result.fixed).push_back(name);
    if (spec.physical[i].free)
      free.push_back({best->physical.data(), static_cast<int>(i), name, result.values[i],
                      params[i].positive, params[i].scale});
  }
  for (size_t l = 0; l < logs.size(); ++l) {
    std::vector<double>& nu = best->nuisance[l];
    for (size_t i = 0; i < Q; ++i) {
      const std::string name = nuisance_names[i] + "[" + std::to_string(l) + "]";
      const bool is_free = spec.NuisanceFree(i, kinds[l]);
      (is_free ? result.free : result.fixed).push_back(name);
      if (is_free)
        free.push_back({nu.data(), static_cast<int>(i), name, nu[i] * NuisanceUnit(model, i), false,
                        NuisanceUnit(model, i)});
    }
  }
  result.logs = score_logs(*best, kinds);
  size_t samples = 0;
  for (const LogFit& f : result.logs) samples += f.fitted_samples;
  result.identifiability_note = spec.IdentifiabilityNote();
  double lag1 = 0.0;
  for (const LogFit& f : result.logs) lag1 = std::max(lag1, f.residual_lag1);
  result.uncertainty = ComputeUncertainty(*best->problem, free, samples, best->summary.final_cost,
                                          model, best->physical.data(), lag1);
  result.termination = ceres::TerminationTypeToString(best->summary.termination_type);
  result.converged = best->summary.termination_type == ceres::CONVERGENCE;
  result.iterations = static_cast<int>(best->summary.iterations.size()) - 1;
  result.final_cost = best->summary.final_cost;
  result.solver_report = best->summary.BriefReport();
  result.diagnostics = Diagnose(result, spec, model_options);
  WithholdUntrustedIntervals(&result);
  // Profile-likelihood ends where the cost is not quadratic (profile_intervals.hpp): each
  // refit holds one parameter and starts the rest on the Jacobian's profile path.
  if (result.uncertainty.Reported() && (second || !SecondSearchFollows(options, result))) {
    const Settings refit_settings{std::min(options.max_iterations, kProfileIterations),
                                  options.function_tolerance, 0};
    auto free_index_of = [&](int physical) {
      for (size_t j = 0; j < free.size(); ++j)
        if (free[j].block == best->physical.data() && free[j].index == physical) return j;
      throw std::logic_error("profile: a held parameter that is not free");
    };
    auto held_cost = [&](const std::vector<double>& x, int held) {
      // Beyond a bound the parameter cannot be: a wall, which the profile's end stops at.
      const double held_value = FromSolver(params[held], x[free_index_of(held)]);
      if (!(held_value >= spec.physical[held].lower && held_value <= spec.physical[held].upper))
        return double(INFINITY);
      std::vector<double> physical = physical_values(*best);
      std::vector<std::vector<double>> nuisance = best->nuisance;
      for (size_t j = 0; j < free.size(); ++j) {
        if (free[j].block == best->physical.data()) {
          physical[free[j].index] = FromSolver(params[free[j].index], x[j]);
          continue;
        }
        for (size_t l = 0; l < logs.size(); ++l)
          if (free[j].block == best->nuisance[l].data()) nuisance[l][free[j].index] = x[j];
      }
      const auto run = solve(*best_set, kinds, physical, nuisance, refit_settings, starts, starts,
                             INFINITY, held);
      return run->usable() ? run->summary.final_cost : double(INFINITY);
    };
    const ProfileReport profile = ProfileIntervals(
        ProfileCallbacks{
            [&](const std::vector<double>& x) { return CostAt(*best, free, x); },
            [&](int i, const std::vector<double>& x) { return held_cost(x, free[i].index); }},
        free, best->physical.data(), model.Identifiable(), Coordinates(free),
        best->summary.final_cost, &result.uncertainty);
    // The diagnostics again, on the intervals as reported ("not determined" uses them).
    result.diagnostics = Diagnose(result, spec, model_options);
    ReportProfile(profile, &result);
  }
  result.wall_time_s = Seconds(t_start);
  return result;
}

}  // namespace

IdentifyResult Identify(const std::vector<StageLog>& logs, const ParameterSpec& spec,
                        const IdentifyOptions& options) {
  IdentifyResult result = SearchAndFit(logs, spec, options, false);
  // The second search keeps the better of the two fits.
  if (!SecondSearchFollows(options, result)) return result;
  IdentifyOptions wider = options;
  wider.initial_state = InitialStateChoice::kEstimate;
  wider.screening_starts = 2 * options.screening_starts;
  wider.seed = options.seed * 0x9e3779b97f4a7c15ull + 0x2545f4914f6cdd1dull;
  IdentifyResult again;
  try {
    again = SearchAndFit(logs, spec, wider, true);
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

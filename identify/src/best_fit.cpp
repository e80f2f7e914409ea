// GlobalSearch's last stages (global_search.hpp): the best fit's step refinement, its result,
// and the profile-likelihood ends of its intervals.

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "global_search.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/identify/diagnostics.hpp"
#include "pzt/identify/misfit.hpp"
#include "pzt/identify/model_cost.hpp"
#include "pzt/identify/noise_model.hpp"
#include "pzt/identify/profile_intervals.hpp"

namespace pzt::identify::detail {

namespace {

// What the profiling changed, in the uncertainty's message and the diagnostics' warnings.
void ReportProfile(const ProfileReport& profile, IdentifyResult* result) {
  auto joined = [](const std::vector<std::string>& names) {
    std::string s;
    for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
    return s;
  };
  if (!profile.profiled.empty())
    result->uncertainty.message += "; the ends of " + joined(profile.profiled) +
                                   " are the profile likelihood's where it is wider (the cost "
                                   "is flatter than quadratic out to the Jacobian's ends)";
  std::vector<std::string>& warnings = result->diagnostics.warnings;
  if (!profile.unbounded.empty())
    warnings.push_back("the logs do not bound " + joined(profile.unbounded) +
                       " on one side: the profile likelihood stays below its 95 % level out to "
                       "30 standard errors, or stops rising before its refits run out, so the "
                       "interval is open there (an infinite end, 0 for a positive parameter's "
                       "low end)");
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
    WithholdIntervals(&result->uncertainty,
                      "the profile likelihood found a lower cost along " +
                          profile.lower_cost_along +
                          " (the fit is not the least-cost one), so intervals that assume the "
                          "minimum global");
  }
}

}  // namespace

// Step refinement of the best fit: the most halvings of the RK4 step, and the evaluation error
// allowed, in noise / sqrt(fitted samples) (a parameter's standard error is of that order).
constexpr int kMaxStepHalvings = 3;
constexpr double kStepErrorAllowance = 1.0;

// Of the logs, the largest ratio of the best fit's evaluation error (its prediction with the
// current steps against the finer ones) to its allowance. Throws InvalidArgument when either
// cannot simulate the fit.
double GlobalSearch::StepErrorOverAllowance(const std::vector<double>& fitted,
                                            const ModelOptions& finer) const {
  double worst = 0.0;
  // The prediction with the current steps is the scoring's.
  const RunScores& scores = solver_.Scored(*best_, kinds_);
  const std::vector<LogFit>& fits = scores.fits;
  for (size_t l = 0; l < logs_.size(); ++l) {
    const std::vector<double> si = solver_.NuisanceSI(*best_, l);
    const std::vector<double>& a = scores.predictions[l];
    const std::vector<double> b =
        PredictOutput(model_, fitted, logs_[l], si, kinds_[l], finer, &(*solver_.full().inputs)[l]);
    const size_t skip = logs_[l].size() - fits[l].fitted_samples;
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
  return worst;
}

// Step refinement (docs/identify.md, "Step refinement"): the RK4 step follows the fastest
// pole, not the input, so an input that changes fast within a step leaves an evaluation error.
// Unlike noise it is systematic: an error of a tenth of the noise can move parameters by
// several of their standard errors. While halving the step moves the best fit's prediction by
// more than its allowance, the fit is polished with the halved step.
void GlobalSearch::RefineSteps() {
  best_set_ = &solver_.full();
  for (int halving = 0; halving < kMaxStepHalvings; ++halving) {
    ModelOptions finer = solver_.model_options();
    finer.stability_fraction /= 2.0;
    finer.max_substeps *= 2;
    const std::vector<double> fitted = solver_.PhysicalValues(*best_);
    double worst = 0.0;
    try {
      worst = StepErrorOverAllowance(fitted, finer);
    } catch (const InvalidArgument&) {
      break;  // the finer steps cannot simulate the fit: keep the steps it was fitted with
    }
    if (worst <= 1.0) break;
    refined_sets_.push_back(solver_.full());  // the same samples, shared
    refined_sets_.back().model = finer;
    // A polish, not a start: it counts in total_iterations, not in starts.
    std::unique_ptr<Run> polished =
        solver_.Solve(refined_sets_.back(), kinds_, fitted, best_->nuisance, full_settings_,
                      starts_ - 1, starts_, INFINITY);
    result_.total_iterations += polished->iterations();
    if (!polished->usable()) break;
    best_ = std::move(polished);
    best_set_ = &refined_sets_.back();
    solver_.set_model_options(finer);
    ++result_.step_halvings;
  }
  result_.model_options = solver_.model_options();
}

// The result of the best fit: values, statistics, uncertainty and diagnostics. Returns its free
// coordinates (in the best run's blocks).
std::vector<FreeCoordinate> GlobalSearch::Finish() {
  result_.values = solver_.PhysicalValues(*best_);
  const std::vector<FreeCoordinate> free = solver_.FreeCoordinates(*best_, kinds_);
  for (size_t i = 0; i < params_.size(); ++i)
    (spec_.physical[i].free ? result_.free : result_.fixed).push_back(params_[i].name);
  const std::vector<std::string> nuisance_names = spec_.NuisanceNames();
  for (size_t l = 0; l < logs_.size(); ++l)
    for (size_t i = 0; i < spec_.nuisance.size(); ++i)
      (spec_.NuisanceFree(i, kinds_[l]) ? result_.free : result_.fixed)
          .push_back(nuisance_names[i] + "[" + std::to_string(l) + "]");
  const RunScores& scores = solver_.Scored(*best_, kinds_);
  result_.logs = scores.fits;
  for (size_t l = 0; l < logs_.size(); ++l) result_.logs[l].initial_state_reason = reasons_[l];
  size_t samples = 0;
  for (const LogFit& f : result_.logs) samples += f.fitted_samples;
  result_.identifiability_note = spec_.IdentifiabilityNote();
  const ResidualCheck& check =
      solver_.CheckResidual(*best_, free, result_.logs, scores.predictions);
  result_.misfit = check.misfit;
  result_.down_weighted = check.down_weighted;
  for (size_t l = 0; l < check.noise.size(); ++l) {
    NoiseModel& in_m = result_.logs[l].noise_model = check.noise[l];
    in_m.rms /= kResidualPerMetre;
    in_m.innovation_rms /= kResidualPerMetre;
  }
  result_.uncertainty =
      ComputeUncertainty(*best_->problem, free, samples, best_->summary.final_cost, model_,
                         best_->physical.data(), check.evaluated ? &check.meat : nullptr);
  result_.termination = ceres::TerminationTypeToString(best_->summary.termination_type);
  result_.converged = best_->summary.termination_type == ceres::CONVERGENCE;
  result_.iterations = best_->iterations();
  result_.final_cost = best_->summary.final_cost;
  result_.solver_report = best_->summary.BriefReport();
  result_.diagnostics = Diagnose(result_, spec_, solver_.model_options());
  WithholdUntrustedIntervals(&result_);
  return free;
}

// The cost of the best fit refitted with free coordinate `held_j` (a model parameter) held at
// its value in x (solver coordinates of the free ones), the rest started from x.
double GlobalSearch::HeldCost(const std::vector<FreeCoordinate>& free, const std::vector<double>& x,
                              size_t held_j, const SolveSettings& settings) const {
  if (free[held_j].block != best_->physical.data())
    throw std::logic_error("profile: a held coordinate that is not a model parameter");
  const int held = free[held_j].index;
  // Beyond a bound the parameter cannot be: a wall, which the profile's end stops at.
  const double held_value = FromSolver(params_[held], x[held_j]);
  if (!(held_value >= spec_.physical[held].lower && held_value <= spec_.physical[held].upper))
    return double(INFINITY);
  std::vector<double> physical = solver_.PhysicalValues(*best_);
  std::vector<std::vector<double>> nuisance = best_->nuisance;
  for (size_t j = 0; j < free.size(); ++j) {
    if (free[j].block == best_->physical.data()) {
      physical[free[j].index] = FromSolver(params_[free[j].index], x[j]);
      continue;
    }
    for (size_t l = 0; l < logs_.size(); ++l)
      if (free[j].block == best_->nuisance[l].data()) nuisance[l][free[j].index] = x[j];
  }
  const auto run = solver_.Solve(*best_set_, kinds_, physical, nuisance, settings, starts_, starts_,
                                 INFINITY, held);
  return run->usable() ? run->summary.final_cost : double(INFINITY);
}

// A profiling refit (one parameter held, the rest from a point near their minimum): iterations.
constexpr int kProfileIterations = 25;

// Profile-likelihood ends where the cost is not quadratic (profile_intervals.hpp): each
// refit holds one parameter and starts the rest on the Jacobian's profile path.
void GlobalSearch::ProfileIntervalEnds(const std::vector<FreeCoordinate>& free) {
  const SolveSettings refit_settings{std::min(options_.max_iterations, kProfileIterations),
                                     options_.function_tolerance, 0};
  const ProfileReport profile = ProfileIntervals(
      ProfileCallbacks{[&](const std::vector<double>& x) { return CostAt(*best_, free, x); },
                       [&](int i, const std::vector<double>& x) {
                         return HeldCost(free, x, static_cast<size_t>(i), refit_settings);
                       }},
      free, best_->physical.data(), model_.Identifiable(), Coordinates(free),
      best_->summary.final_cost, &result_.uncertainty);
  // The diagnostics again, on the intervals as reported ("not determined" uses them).
  result_.diagnostics = Diagnose(result_, spec_, solver_.model_options());
  ReportProfile(profile, &result_);
}

}  // namespace pzt::identify::detail

#pragma once
// How the global search (global_search.hpp) solves one start: the Ceres problem of a start on
// a set of logs, the statistics of the fit it reaches, and the draws of further starts
// (internal to the library).

#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <ceres/ceres.h>

#include "pzt/identify/log_prediction.hpp"
#include "pzt/identify/misfit.hpp"
#include "pzt/identify/model_cost.hpp"
#include "pzt/identify/residual_sums.hpp"

namespace pzt::identify::detail {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since);

// The logs a start is solved on: the logs themselves, or every stride-th sample of them for
// the screening of starts (docs/identify.md, "Global search").
// Copies of a set share its samples (the step refinement's sets differ only in the model
// options), and the full set reads the logs' outputs where they are: a long log is held once.
struct LogSet {
  std::shared_ptr<const std::vector<SampledSignal>> inputs;  // per log
  std::vector<const std::vector<double>*> y_m;               // per log: the measured output
  std::shared_ptr<const std::vector<std::vector<double>>> decimated_y_m;  // y_m's, if strided
  size_t skip = 0;
  ModelOptions model;
  size_t size() const { return y_m.size(); }
};

// The residual of a fit against its noise models (StartSolver::CheckResidual).
struct ResidualCheck {
  bool evaluated = false;         // false: Ceres could not evaluate the Jacobian
  std::vector<NoiseModel> noise;  // per log, in the cost's units
  Eigen::MatrixXd meat;           // J' Sigma J over the logs, the free coordinates'
  MisfitReport misfit;
  size_t down_weighted = 0;  // samples beyond the robust loss's scale
};

// One start: the parameter blocks Ceres works on, and the problem that owns the costs.
// Per log, a run's fit statistics and prediction, and what they were computed for.
struct RunScores {
  std::vector<InitialStateKind> kinds;
  double stability_fraction;
  int max_substeps;
  std::vector<double> physical;
  std::vector<std::vector<double>> nuisance;
  std::vector<LogFit> fits;
  std::vector<std::vector<double>> predictions;
};

struct Run {
  std::vector<double> physical;  // solver coordinates
  std::vector<std::vector<double>> nuisance;
  // The problem solved: each log's residuals reduced to a few rows unless the loss is robust
  // (LogCostSpec::reduced), so the cost, J'J and J'r are the samples' but not the rows.
  std::unique_ptr<ceres::Problem> problem;
  const LogSet* set = nullptr;  // the log set it was solved on
  int held = -1;                // a free parameter held at its start (-1: none)
  ceres::Solver::Summary summary;
  // The residual check at the solution, once made (for the initial-state kinds it was made
  // with): the search asks whether a run leaves white noise several times, the result once.
  std::unique_ptr<const ResidualCheck> check;
  std::vector<InitialStateKind> check_kinds;
  // The logs scored at the solution (StartSolver::Scored), once per kinds, model options and
  // values: the search, the step check and the result score the same run several times.
  mutable std::unique_ptr<const struct RunScores> scores;
  // Ceres' iterations, not counting its evaluation of the start (iteration 0).
  int iterations() const { return static_cast<int>(summary.iterations.size()) - 1; }
  bool usable() const {
    return summary.termination_type != ceres::FAILURE && std::isfinite(summary.final_cost) &&
           summary.IsSolutionUsable();
  }
};

// The free coordinates' current solver values.
std::vector<double> Coordinates(const std::vector<FreeCoordinate>& free);
// The cost of run's problem at solver coordinates x of the free ones (+inf where it cannot be
// evaluated); run's values are left as they were.
double CostAt(Run& run, const std::vector<FreeCoordinate>& free, const std::vector<double>& x);

// The full fits' starts: physical values, nuisance in solver units, initial-state kinds.
struct Start {
  std::vector<double> physical;
  std::vector<std::vector<double>> nuisance;
  std::vector<InitialStateKind> kinds;
};

// How long a solve runs: iterations at most, Ceres' function tolerance, and EarlyAbandonment's
// patience (0: never abandoned) and margin.
struct SolveSettings {
  int max_iterations;
  double function_tolerance;
  int abandon_after;
  double abandon_margin = 1.5;  // EarlyAbandonment's margin over the cost to beat
};

// Solves starts on the logs as the spec and options say. The arguments are validated and
// outlive the solver.
class StartSolver {
 public:
  StartSolver(const std::vector<StageLog>& logs, const ParameterSpec& spec,
              const IdentifyOptions& options);

  // When the search started (progress lines and wall time count from it).
  Clock::time_point start_time() const { return t_start_; }
  // The model evaluated as the fit needs it: with the derivatives of the free parameters (and
  // the step refinement's finer steps once it sets them).
  const ModelOptions& model_options() const { return model_options_; }
  void set_model_options(const ModelOptions& options) { model_options_ = options; }
  const LogSet& full() const { return full_; }                     // the logs themselves
  double nyquist_rad_per_s() const { return nyquist_rad_per_s_; }  // the slowest log's

  // SI value of nuisance slot i from solver coordinates, and back.
  double NuisanceUnit(size_t i) const;
  // Log l's nuisance values of run in SI units.
  std::vector<double> NuisanceSI(const Run& run, size_t l) const;
  // Every stride-th sample of the logs (1: the logs themselves), with the current model options.
  LogSet MakeLogSet(size_t stride) const;
  // The model's default start for logs of the given initial-state kind, within the bounds.
  std::vector<double> ClampedDefaultStart(const std::vector<bool>& given,
                                          const std::vector<double>& values,
                                          InitialStateKind kind) const;
  // Nuisance values in solver units: given ones as given, the offset at the mean residual of
  // the start model, the rest 0 (an estimated x0, v0 enter the response linearly).
  std::vector<std::vector<double>> NuisanceStart(const std::vector<InitialStateKind>& kind,
                                                 const std::vector<double>& physical) const;
  // Solves a start on set. physical: values; nuisance: solver units. index, starts: for the
  // progress lines. best_cost: the best final cost of the earlier starts (infinity for the
  // first; a finite one lets settings abandon the start). held: a free parameter held at its
  // start value (-1: none).
  std::unique_ptr<Run> Solve(const LogSet& set, const std::vector<InitialStateKind>& kind,
                             const std::vector<double>& start_physical,
                             const std::vector<std::vector<double>>& nuisance,
                             const SolveSettings& settings, int index, int starts, double best_cost,
                             int held = -1) const;
  // The problem of run's parameters on set: each log's cost (its residuals reduced to a few rows
  // when `reduced`), bounds, and manifolds holding the fixed coordinates (and `held`).
  std::unique_ptr<ceres::Problem> BuildProblem(const LogSet& set,
                                               const std::vector<InitialStateKind>& kind, Run& run,
                                               int held, bool reduced) const;
  // The run's parameter values: fixed ones exactly as given, not through exp(log(v)).
  std::vector<double> PhysicalValues(const Run& run) const;
  // Per log, the fit's statistics at the run's solution (initial_state_reason left empty).
  // predictions: each log's prediction, when not null.
  std::vector<LogFit> ScoreLogs(const Run& run, const std::vector<InitialStateKind>& kind,
                                std::vector<std::vector<double>>* predictions = nullptr) const;
  // The same, kept in run.scores while the run's values, the kinds and the model options stay.
  const RunScores& Scored(const Run& run, const std::vector<InitialStateKind>& kind) const;
  // The free coordinates of run (the model's free parameters, then each log's free nuisance
  // ones), as the covariance and the profile see them.
  std::vector<FreeCoordinate> FreeCoordinates(const Run& run,
                                              const std::vector<InitialStateKind>& kind) const;
  // The residual of run (scored as fits, with predictions) against its noise models: the
  // noise models fitted to the residual of the fitted samples, J' Sigma J under them, and the
  // misfit test, the Jacobian's rows streamed through ResidualSums (a robust loss's problem
  // has them per sample already). Under a robust loss the residual's outliers are clipped at 3
  // robust standard deviations (the Huber score), so that the noise model, the intervals and
  // the test are the inliers'. Not evaluated (white-noise intervals, no test) when the
  // Jacobian cannot be. Made once per run and kinds: kept in run.check.
  const ResidualCheck& CheckResidual(Run& run, const std::vector<FreeCoordinate>& free,
                                     const std::vector<LogFit>& fits,
                                     const std::vector<std::vector<double>>& predictions) const;
  // Whether the run leaves only noise: white noise at the noise level (ResidualIsWhiteNoise),
  // or, where the top of every log's band is attenuated (an anti-alias or decimation filter,
  // for which the white-noise level reads low: NoiseModel::TopAttenuated), no structure in the
  // misfit test. Nothing is then left for another start to find.
  bool LeavesWhiteNoise(Run& run, const std::vector<InitialStateKind>& kind) const;
  // A start drawn around centre. A draw whose fastest pole is beyond max_pole_rad_per_s (the
  // samples' Nyquist frequency) is drawn again (up to 20 times): the log cannot resolve such a
  // start, and simulating it costs many steps.
  std::vector<double> Draw(std::mt19937_64& rng, double max_pole_rad_per_s,
                           const std::vector<double>& centre);

 private:
  // Log l's cost on set (its residuals reduced to a few rows when `reduced`).
  LogCostSpec CostSpec(const LogSet& set, size_t l, InitialStateKind kind, bool reduced) const;
  // Streams log l's Jacobian rows of the free coordinates at run's solution from sample
  // `first` on into sums (one evaluation of its reduced cost). False when it cannot be
  // evaluated.
  bool StreamJacobian(const Run& run, size_t l, InitialStateKind kind,
                      const std::vector<FreeCoordinate>& free, size_t first,
                      ResidualSums* sums) const;
  const std::vector<StageLog>& logs_;
  const ParameterSpec& spec_;
  const IdentifyOptions& options_;
  const Clock::time_point t_start_;
  const Model& model_;
  const std::vector<ParameterInfo>& params_;
  const size_t P_, Q_;  // physical and nuisance slots
  ModelOptions model_options_;
  const std::shared_ptr<const ceres::LossFunction> loss_;
  const bool with_delay_;
  const LogSet full_;
  const double nyquist_rad_per_s_;
  std::uniform_real_distribution<double> unit_{-1.0, 1.0};
};

}  // namespace pzt::identify::detail

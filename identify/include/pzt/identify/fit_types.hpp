#pragma once
// The types identification shares between its stages and its callers: the options of a fit,
// a log's fit statistics, the linear baseline and the result. The entry point, Identify, is in
// identify.hpp; the lower stages (start_solver, global_search, diagnostics, fit_json) include
// this header, never that one.

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "pzt/core/named_values.hpp"
#include "pzt/identify/fitted_lines.hpp"
#include "pzt/identify/independent_noise.hpp"
#include "pzt/identify/misfit.hpp"
#include "pzt/identify/model.hpp"
#include "pzt/identify/parameter_spec.hpp"
#include "pzt/identify/stage_log.hpp"
#include "pzt/identify/uncertainty.hpp"

namespace pzt::identify {

enum class LossKind { kNone, kHuber, kCauchy };
inline constexpr NamedValue<LossKind> kLossKindNames[] = {
    {LossKind::kNone, "none"}, {LossKind::kHuber, "huber"}, {LossKind::kCauchy, "cauchy"}};
LossKind ParseLossKind(const std::string& name);  // others list the valid
std::string LossKindName(LossKind kind);

// How each log's initial state is chosen: auto decides per log from the data (see
// ChooseInitialState), the others apply to every log.
enum class InitialStateChoice { kAuto, kRest, kZeroHistory, kEstimate };
inline constexpr NamedValue<InitialStateChoice> kInitialStateChoiceNames[] = {
    {InitialStateChoice::kAuto, "auto"},
    {InitialStateChoice::kRest, kInitialStateKindNames[0].name},
    {InitialStateChoice::kZeroHistory, kInitialStateKindNames[1].name},
    {InitialStateChoice::kEstimate, kInitialStateKindNames[2].name}};
InitialStateChoice ParseInitialStateChoice(const std::string& name);
std::string InitialStateChoiceName(InitialStateChoice choice);

struct IdentifyOptions {
  LossKind loss = LossKind::kNone;
  // Residual [m] beyond which a robust loss down-weights a sample; ~3x the sensor noise.
  double loss_scale_m = 1e-7;
  // Starts besides the default one. Each multiplies the default's free positive parameters by
  // exp(U(-ln s, ln s)) with s = multistart_spread (s^2 for the first two, the stage's m and b,
  // whose plausible range is wider) and shifts the others by U(-1, 1) of their scale; the
  // lowest final cost wins.
  int multistart = 0;
  double multistart_spread = 3.0;
  uint64_t seed = 1;  // of the multi-start draws
  // A start after the first is abandoned when, after this many iterations, its cost is still
  // above 1.5 times the best final cost so far and no longer falling by 1 % per iteration
  // (0: never).
  int abandon_after_iterations = 0;
  // Global search (docs/identify.md, "Global search"): besides the default start, this many
  // seeded draws (spread as for multistart) are screened by a short fit on a decimated copy of
  // the logs, and the best screened starts get the full fit (0: the default start only).
  int screening_starts = 8;
  // The search runs even when the default start's fit leaves a residual like white noise (by
  // default it is then skipped: ResidualIsWhiteNoise, docs/identify.md).
  bool always_search = false;
  int max_iterations = 200;  // Levenberg-Marquardt iterations per start
  // Ceres: stop when |delta cost| / cost < function_tolerance, or
  // |delta x| < parameter_tolerance (|x| + parameter_tolerance), or max |gradient| <
  // gradient_tolerance (cost in um^2). A parameter moved by one standard error changes the cost
  // by about 1/N of itself, so 1e-7 stops within a few percent of a standard error at N = 10k.
  double function_tolerance = 1e-7;
  double parameter_tolerance = 1e-8;
  double gradient_tolerance = 1e-10;
  int threads = 1;  // Ceres threads for residual and Jacobian evaluation
  InitialStateChoice initial_state = InitialStateChoice::kAuto;
  // The first skip_samples samples of every log are simulated but not fitted.
  size_t skip_samples = 0;
  // Progress lines go to progress_stream (none if null) once a fit has run this long [s].
  double progress_after_s = 1.0;
  std::ostream* progress_stream = nullptr;
  ModelOptions model;
  // The output delay when the spec holds it at its default 0 (neither --fix delay nor --free
  // delay): when the fit's residual has delay-like structure (misfit.hpp), the delay is
  // profiled over 0 .. delay_search_samples sample intervals and, where the least cost is not
  // at 0, fitted free (docs/identify.md, "Delay"). 0: the delay stays 0.
  int delay_search_samples = 3;
  // The sensor's noise as the user knows it [m RMS] (0: not given), and the bandwidth it is
  // given over [Hz] (0: the whole band, white up to the Nyquist frequency). Checked against
  // the residual's noise model (independent_noise.hpp).
  double sensor_noise_m = 0.0;
  double sensor_noise_bandwidth_Hz = 0.0;
  // The residual's spectral lines (mains hum, not a periodic input's harmonics) fitted as
  // nuisance sinusoids, an amplitude and a phase per line and log (fitted_lines.hpp).
  bool fit_lines = false;
  void Validate() const;
};

struct LogFit {
  std::string file;
  std::string segment;  // StageLog::segment: which part of the file (after a split at gaps)
  size_t samples = 0;
  size_t fitted_samples = 0;  // fit logs: those the cost fitted (not skipped)
  double rmse_m = 0.0, max_abs_error_m = 0.0;
  double fit_percent = 0.0;  // 100 (1 - ||y - yhat|| / ||y - mean(y)||)
  double offset_m = 0.0, drift_m_per_s = 0.0, delay_s = 0.0;
  InitialStateKind initial_state = InitialStateKind::kRest;
  std::string initial_state_reason;
  std::vector<double> state0;  // the model's InitialStates() values at the first sample
  // Of the residual (fit logs only): white-noise level from its third differences, lag-1
  // autocorrelation; and the median sample interval.
  double noise_m = 0.0, residual_lag1 = 0.0, sample_interval_s = 0.0;
  // Fit logs: the noise over the whole band (noise_model.hpp), fitted to the residual, in m.
  NoiseModel noise_model;
  // Fit logs: a noise level independent of the residual (the user's, or period-to-period)
  // against the residual's noise model (independent_noise.hpp).
  IndependentNoise independent_noise;
  // Fit logs: the residual's spectral lines (spectral_lines.hpp), the strongest first.
  std::vector<SpectralLine> spectral_lines;
  // Fit logs with IdentifyOptions::fit_lines: the lines fitted as nuisance sinusoids.
  std::vector<FittedLine> fitted_lines;
};

// The static linear model x = g u + offset, for comparison: g and offset by least squares on
// the fit logs (offset per log), offset alone refitted on a validation log.
// How the output delay was chosen (IdentifyOptions::delay_search_samples).
struct DelaySearch {
  // "given" (fixed by the spec), "free" (the spec frees it), "zero" (default 0, no delay-like
  // structure, or the search off), "profiled" (searched: the least cost at 0), "fitted"
  // (searched, and fitted free from the profile's least-cost delay).
  std::string how = "given";
  double statistic = 0.0, critical = 0.0;  // the delay-like misfit test that started it
  std::vector<double> profile_cost_um2;    // per delay of 0, 1, .. sample intervals
  int samples = 0;                         // the profile's least-cost delay
  std::string note;                        // what was done and why, for the message
};

struct LinearBaseline {
  double gain_m_per_V = 0.0;
  std::vector<LogFit> logs, validation;
};

// What the fit's residual says (diagnostics.hpp, Diagnose).
struct Diagnostics {
  double noise_m = 0.0;          // pooled estimate over the fit logs
  double rmse_over_noise = 0.0;  // pooled RMSE / noise: ~1 when the model explains the data
  std::vector<std::string> warnings;
};

struct IdentifyResult {
  ModelPtr model;
  std::vector<double> values;            // model->Parameters() order
  std::vector<std::string> free, fixed;  // fixed includes nuisance parameters held constant
  std::string identifiability_note;
  Uncertainty uncertainty;
  std::vector<LogFit> logs;
  LinearBaseline linear;
  std::string termination = "Identify() was not called.";
  bool converged = false;
  int iterations = 0;  // of the winning start
  int total_iterations = 0;
  // Full fits, the default start's first (its probe, then its polish when the probe was white
  // but unconverged); iterations counts the winning fit's alone, total_iterations all of them.
  int starts = 0, best_start = -1;
  bool search_skipped = false;  // the default start's fit left white noise (no screening)
  int screened = 0;             // screening fits (starts x initial-state kinds tried)
  int screening_iterations = 0;
  int escalated = 0;  // full fits added because the best one did not leave white noise, or none
                      // was usable
  int regridded = 0;  // full fits from the default start's grid re-run (StartGroups)
  bool second_search = false;  // a window's second global search ran (counts include it)
  // How the model was evaluated: the given options with stability_fraction halved (about twice
  // the RK4 steps per sample) step_halvings times by the step refinement, and free_parameters
  // set (a free n takes the generalized update). Predictions of other logs use the same.
  ModelOptions model_options;
  int step_halvings = 0;
  double final_cost = 0.0;  // 1/2 sum of squared residuals in um^2
  double wall_time_s = 0.0;
  std::string solver_report;  // Ceres' brief report of the winning start
  // The residual's structure against the noise models (misfit.hpp): when it fires, the
  // intervals are withheld and the diagnostics say what kind of structure and what to do.
  MisfitReport misfit;
  // Under a robust loss: the fitted samples whose residual is beyond the loss scale (the loss
  // down-weights them).
  size_t down_weighted = 0;
  DelaySearch delay;
  Diagnostics diagnostics;
};

}  // namespace pzt::identify

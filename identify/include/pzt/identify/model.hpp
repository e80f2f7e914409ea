#pragma once
// The seam between identify and the model it fits, in the way Ceres separates the solver from
// a cost functor: identify (starts, Ceres, nuisance terms, diagnostics, intervals, fit.json)
// knows a model only through this interface, and a model knows nothing of Ceres.
//
// A model is a set of equations (ModelEquations below, templated on the scalar so that the same
// code gives residuals with double and Jacobians with ceres::Jet) plus the facts identify needs
// to present it: its tag, its parameters with units and positivity, the combinations a log can
// determine, its default start. ModelFor<Equations> (model_cost.hpp) turns equations into a
// Model; the registry (model_registry.cpp) lists the models by tag, one line each.

#include <array>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "pzt/core/named_values.hpp"
#include "pzt/core/signals.hpp"
#include "pzt/identify/stage_log.hpp"

namespace ceres {
class CostFunction;
}

namespace pzt::identify {

struct ParameterInfo {
  std::string name;  // as in --free/--fix and fit.json
  std::string unit;  // "kg", "N s/m", "-"
  // Positive parameters enter the solver as logarithms, so no step makes them zero or negative,
  // and their intervals are asymmetric; the others enter as value / scale.
  bool positive = true;
  double scale = 1.0;
  bool free_by_default = true;
  double default_value = 0.0;  // the value of a parameter fixed by default
  // Multi-start draws multiply a positive parameter by exp(U(-1, 1) ln(spread)^start_spread):
  // 2 for parameters whose plausible range is wider, 0 for one not drawn.
  double start_spread = 1.0;
  // Default bounds of the parameter when free (physical values; --bounds replaces them).
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  // A fixed parameter whose value, unless given, the model derives from the training logs
  // (ValuesFromLogs): e.g. the Prandtl-Ishlinskii thresholds, placed within the input's range.
  bool from_logs = false;
};

// A product of powers of positive parameters that the logs determine even where the factors are
// not determined separately, e.g. m/k = m^1 k^-1 when only voltage and displacement are logged.
struct Combination {
  std::string name, unit;  // "m_over_k_s2", "s^2"
  std::vector<std::pair<std::string, double>> powers;
};

// How the state at the first sample is obtained (docs/identify.md, "Initial state").
enum class InitialStateKind {
  kRest,         // at rest in equilibrium with the first input sample; the memory state free
  kZeroHistory,  // at rest at zero input with no history; the input jumps to u(0) at t0
  kEstimate,     // every state at the first sample estimated as a nuisance parameter
};
inline constexpr NamedValue<InitialStateKind> kInitialStateKindNames[] = {
    {InitialStateKind::kRest, "rest"},
    {InitialStateKind::kZeroHistory, "zero-history"},
    {InitialStateKind::kEstimate, "estimate"}};
std::string InitialStateKindName(InitialStateKind kind);

// InputHold (pzt/core/signals.hpp): linear between samples, or a DAC's zero-order hold.
inline constexpr NamedValue<InputHold> kInputHoldNames[] = {{InputHold::kLinear, "linear"},
                                                            {InputHold::kZeroOrderHold, "zoh"}};
InputHold ParseInputHold(const std::string& name);
std::string InputHoldName(InputHold hold);

struct ModelOptions {
  // Runge-Kutta 4 step: at most the median sample interval and at most
  // stability_fraction / |fastest pole| (RK4 is stable up to |h lambda| = 2.78; 0.5 keeps the
  // local error below ~3e-4 of the fast mode). The number of steps per sample adapts.
  double stability_fraction = 0.5;
  // Steps per sample interval beyond which a run is refused (the cost functor returns false and
  // Ceres shrinks its step): such poles are far beyond what the sample rate resolves.
  int max_substeps = 64;
  double divergence_limit_m = 1.0;  // |output| beyond this is a diverged run
  InputHold input_hold = InputHold::kLinear;
  // Which of the model's parameters the fit estimates (Parameters() order; empty: none known).
  // A model may evaluate differently where a derivative is needed: the piezo stage takes the
  // generalized hysteresis update when n is free, even at n = 1, so that n has a derivative.
  std::vector<bool> free_parameters;
  void Validate() const;
};

// The per-log nuisance block: these, then the model's initial states. The solver sees offset
// and drift in um and um/s and delay in ms (SI = internal * unit), so that Jacobian columns have
// similar scales and the covariance's rank test is about information, not units.
enum NuisanceIndex { kOffset, kDrift, kDelay, kNuisanceBase };
constexpr std::array<double, kNuisanceBase> kNuisanceUnit = {1e-6, 1e-6, 1e-3};
const std::array<std::string, kNuisanceBase>& BaseNuisanceNames();  // offset, drift, delay

// What a model's simulation of one log gets besides its parameters.
struct SimulationInput {
  const SampledSignal* input;  // the logged input, sample times = output times
  InitialStateKind initial = InitialStateKind::kRest;
  const ModelOptions* options;
};

// What the registry's test battery (tests/identify/model_battery_test.cpp) runs every model on:
// typical parameters, a set whose run is refused, and a generated log's input and noise. The
// battery checks the cost's Jacobian against central differences, the rest equilibrium, the
// refusal, and that a fit of a log generated with `values` recovers them within its intervals.
struct ModelExample {
  std::vector<double> values;   // typical physical values, Parameters() order
  std::vector<double> refused;  // a set whose simulation diverges or is refused
  std::vector<double> t_s, u;   // the generated log's input (InputUnit())
  double noise_m = 0.0;         // output noise of the generated log [m]
  InitialStateKind initial = InitialStateKind::kRest;  // how the generated log starts
  // Jacobian columns agree with central differences to this fraction of the largest entry.
  double jacobian_tolerance = 1e-5;
};
// The input of an example log: mean + a multisine of equal lines from f_lo to f_hi with
// Schroeder phases (a low crest factor, no random numbers), scaled to `rms`, at `rate_Hz`.
void SetExampleMultisine(double rate_Hz, size_t samples, double mean, double rms, double f_lo_Hz,
                         double f_hi_Hz, ModelExample* example);

class Model {
 public:
  virtual ~Model() = default;
  virtual const std::string& Tag() const = 0;      // "piezo-stage"; fit.json "model"
  virtual const std::string& Summary() const = 0;  // one line for --help
  // SI unit of the logged input that drives the model: "V" (a voltage), "N" (a force). Logs
  // whose input column declares the other quantity are refused (CheckInputUnits).
  virtual const std::string& InputUnit() const = 0;
  virtual const std::vector<ParameterInfo>& Parameters() const = 0;
  // The states at the first sample that kEstimate estimates ("x0", "v0", "h0"), in SI units
  // of the model; `scale` is their solver scale. Under kRest only those with
  // free_by_default are free (the memory state).
  virtual const std::vector<ParameterInfo>& InitialStates() const = 0;
  virtual const std::vector<Combination>& Identifiable() const = 0;
  // Refuses a set of free parameters the logs cannot determine, with the reason (throws
  // InvalidArgument); returns a note for the output about what is relative to what, or "".
  virtual std::string CheckFreeSet(const std::vector<bool>& free,
                                   const std::vector<double>& values) const = 0;
  // Start values of every parameter from the logs; given[i] says which are set by the user
  // (fixed, or a start value), those keep values[i]. initial: how the first log starts.
  virtual std::vector<double> DefaultStart(const std::vector<StageLog>& logs,
                                           const std::vector<bool>& given,
                                           std::vector<double> values, InitialStateKind initial,
                                           const ModelOptions& options) const = 0;
  // Groups of parameters that DefaultStart searches together (the piezo stage: the mechanics
  // m, b, k, and the loop d, alpha, beta, gamma, n). After a fit that does not explain its log,
  // the grid runs once per group with the other groups held at the fit's values, so that a fit
  // that found one part of the model but not the other restarts from a better one (none: no
  // such restarts).
  virtual std::vector<std::vector<std::string>> StartGroups() const { return {}; }
  // True when DefaultStart is the minimum over the parameters that have local minima (the
  // linear ones solved for each candidate: variable projection): the global search's random
  // starts are then skipped (as --screening-starts 0).
  virtual bool StartIsGlobal() const { return false; }
  // Fastest pole [rad/s] of the parameters (physical values), for the adaptive step and walls.
  virtual double FastestPole_rad_per_s(const std::vector<double>& values) const = 0;
  // The response at every sample of `in` (no offset, delay or drift: those are identify's).
  // initial_state: the InitialStates() values (used as kind says). False when the run diverges
  // or hits a wall.
  virtual bool Simulate(const std::vector<double>& values, const SimulationInput& in,
                        const double* initial_state, std::vector<double>* output,
                        std::vector<double>* output_rate) const = 0;
  // The autodiff cost of one log (model_cost.hpp builds it for every ModelFor).
  virtual ceres::CostFunction* MakeCost(const struct LogCostSpec& spec) const = 0;
  // Warnings about a fitted parameter set that only the model can recognise (a term switched
  // off, a pole beyond what the sample interval resolves), one sentence each.
  virtual std::vector<std::string> Warnings(const std::vector<double>& values,
                                            const std::vector<bool>& free,
                                            double sample_interval_s) const {
    (void)values, (void)free, (void)sample_interval_s;
    return {};
  }
  // The unit rules of this model (plausibility.hpp): a fitted parameter set or logs implausible
  // in the units the logs declared (a mass 1e6 too large from a time column in ms), one warning
  // each naming the likely mistake. None by default.
  virtual std::vector<std::string> PlausibilityWarnings(const std::vector<double>& values,
                                                        const std::vector<StageLog>& logs) const {
    (void)values, (void)logs;
    return {};
  }
  // The values of the from_logs parameters (ParameterInfo) from the training logs; the others
  // are returned as given. Identify calls it for the from_logs parameters the user did not set.
  virtual std::vector<double> ValuesFromLogs(const std::vector<StageLog>& logs,
                                             std::vector<double> values) const {
    (void)logs;
    return values;
  }
  // The registry's test battery's case for this model (ModelExample above).
  virtual ModelExample Example() const = 0;
  // fit.json "parameters" (what `pzt simulate --plant` reads for this model).
  virtual nlohmann::json ParametersJson(const std::vector<double>& values) const;
};

using ModelPtr = std::shared_ptr<const Model>;

// The registered models (model_registry.cpp); FindModel throws InvalidArgument listing the tags.
const std::vector<ModelPtr>& ModelRegistry();
ModelPtr FindModel(const std::string& tag);
std::string ModelTags();  // "piezo-stage, ..." for messages
// One line per model: tag, parameter count (free by default / all), summary (--list-models).
std::string ModelListing();
// One line per model: its parameter and initial-state names (--free's help).
std::string ParameterNamesHelp();
constexpr const char* kDefaultModel = "piezo-stage";

}  // namespace pzt::identify

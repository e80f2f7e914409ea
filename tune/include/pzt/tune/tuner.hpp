#pragma once
// The one interface every tuner implements, and the registry that finds tuners by name.
// Adding a tuner is one file (its options, its loop, its TunerInfo factory XInfo()), one line
// in registry.cpp and its source line in tune/CMakeLists.txt; the conformance tests, the CLI
// and bench pick it up from the registry (docs/architecture.md counts the places).

#include <functional>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "pzt/tune/callbacks.hpp"
#include "pzt/tune/objective.hpp"
#include "pzt/tune/options.hpp"
#include "pzt/tune/parameters.hpp"

namespace pzt::tune {

// How a tuner's own loop ended; the wrapper's stop conditions take precedence.
struct TunerOutcome {
  Termination termination = Termination::kIterations;
  int native_code = 0;
  std::string message;
};

class Tuner {
 public:
  virtual ~Tuner() = default;
  virtual std::string name() const = 0;
  // Global tuners search the whole box; local ones improve options.initial_point.
  virtual bool is_global() const = 0;
  // The tuner's loop. Every evaluation goes through objective; rng is the run's only source
  // of randomness and is used only on the calling thread.
  virtual TunerOutcome Run(Objective& objective, const TuneOptions& options,
                           std::mt19937_64& rng) const = 0;
};

// The shape of most tuners: options validated on construction, a fixed name and scope. A
// tuner derives from TunerWith<ItsOptions> and defines Run.
template <typename Options>
class TunerWith : public Tuner {
 public:
  TunerWith(Options options, std::string name, bool global)
      : options_(std::move(options)), name_(std::move(name)), global_(global) {
    options_.Validate();
  }
  std::string name() const override { return name_; }
  bool is_global() const override { return global_; }
  const Options& options() const { return options_; }

 protected:
  Options options_;

 private:
  std::string name_;
  bool global_;
};

// Runs a tuner on a problem: validates the options, seeds the RNG, calls the callbacks'
// OnBegin / OnEnd, and returns the best point the wrapper saw.
TuneResult Minimize(const Tuner& tuner, const Problem& problem, const TuneOptions& options,
                    const std::vector<Callback*>& callbacks = {});

// One run of the conformance battery (tests/tune/conformance_test.cpp) and what it allows,
// so that the tests name no tuner.
struct ConformanceCase {
  std::string name;  // the full name: "pso", "nlopt:GN_DIRECT_L"
  // Evaluations the tuner may use, as a multiple of every test's budget (the evolution
  // strategies ISRES and ESCH converge slowly near an optimum).
  long budget_factor = 1;
  // The known-optimum tests allow a gap of 1 % of the optimum times this (ESCH: 20).
  double optimum_gap_factor = 1.0;
};

struct TunerInfo {
  std::string name;     // "pso", or a family prefix "nlopt" for "nlopt:ALGO"
  std::string summary;  // one line for --help
  // How the tuner sizes itself to a budget of evaluations and what else may end it earlier,
  // one sentence for --help, docs and reports (its "convergence rule").
  std::string budget_rule;
  // False when the tuner's library keeps process-wide state, so that two of its runs must
  // not overlap in one process (pzt bench --jobs serialises them; other runs go on).
  bool concurrent_runs = true;
  // variant: the text after "name:" (empty without); params: the tuner's hyperparameters;
  // budget: the run's max_evaluations, or 0 when unknown. Hyperparameters that set the
  // length of the tuner's own loop (iterations, generations) and that params does not give
  // are sized from the budget so that the budget, not the loop count, ends the run.
  using Factory = std::function<std::unique_ptr<Tuner>(const std::string& variant,
                                                       Parameters& params, long budget)>;
  Factory make;
  // True for a family chosen by variant, "nlopt:ALGO" (TunerNames shows "nlopt:ALGO").
  bool has_variants = false;
  // What the conformance tests run ("nlopt:GN_DIRECT_L", ...), with their allowances.
  std::vector<ConformanceCase> conformance;
};

// For factories: a tuner without variants refuses "pso:x"; a family needs one, "nlopt:ALGO"
// (example: "nlopt:LN_BOBYQA").
void RequireNoVariant(const std::string& tuner, const std::string& variant);
void RequireVariant(const std::string& tuner, const std::string& variant,
                    const std::string& example);

// TunerInfo::make of a tuner without variants: `read` fills the options from the
// hyperparameters (defaults where absent, loop lengths sized to the budget), keys it did not
// read are refused, and T is built from the options.
template <typename T, typename Options>
TunerInfo::Factory OptionsFactory(std::string tuner,
                                  void (*read)(Parameters& params, long budget, Options* options)) {
  return [tuner, read](const std::string& variant, Parameters& p,
                       long budget) -> std::unique_ptr<Tuner> {
    RequireNoVariant(tuner, variant);
    Options o;
    read(p, budget, &o);
    p.CheckAllRead(tuner);
    return std::make_unique<T>(o);
  };
}

const std::vector<TunerInfo>& TunerRegistry();
// The registry entry of "pso", "nlopt:LN_BOBYQA", ...; unknown names are InvalidArgument
// errors listing the valid ones.
const TunerInfo& FindTuner(const std::string& name);
// "pso", "ga", "nlopt:LN_BOBYQA", "ipopt". Unknown names and unknown or invalid
// hyperparameters are InvalidArgument errors that list the valid ones. budget: as
// TunerInfo::make (0 = the tuner's defaults). read, when given, receives the parameters with
// the keys the factory asked for and their values (given or default).
std::unique_ptr<Tuner> CreateTuner(const std::string& name, const Parameters& params = {},
                                   long budget = 0, Parameters* read = nullptr);
std::vector<std::string> TunerNames();  // for messages: "pso, ga, nlopt:ALGO, ipopt"
// The hyperparameters a tuner reads (taken from its factory, so the list cannot go stale).
std::vector<std::string> TunerParameterNames(const std::string& name);
// Every hyperparameter of the tuner with the value a run of this budget uses (params
// given, defaults otherwise, loop lengths sized to the budget): "iterations" -> "75".
std::map<std::string, std::string> TunerParameterValues(const std::string& name,
                                                        const Parameters& params = {},
                                                        long budget = 0);
// Rounds up: loops of `per_round` evaluations after `first` evaluations that reach budget.
// The budget stops the last round part-way, so the run uses exactly budget evaluations.
int RoundsForBudget(long budget, long first, long per_round);

}  // namespace pzt::tune

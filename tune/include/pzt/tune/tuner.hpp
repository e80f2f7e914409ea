#pragma once
// The one interface every tuner implements, and the registry that finds tuners by name.
// TODO(lead-arch): point to the tuner recipe, with its measured places, in docs/architecture.md.

#include <functional>
#include <map>
#include <memory>
#include <random>
#include <string>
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

// Runs a tuner on a problem: validates the options, seeds the RNG, calls the callbacks'
// OnBegin / OnEnd, and returns the best point the wrapper saw.
TuneResult Minimize(const Tuner& tuner, const Problem& problem, const TuneOptions& options,
                    const std::vector<Callback*>& callbacks = {});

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
  std::function<std::unique_ptr<Tuner>(const std::string& variant, Parameters& params, long budget)>
      make;
  // Full names the conformance tests run ("nlopt:GN_DIRECT_L", ...).
  std::vector<std::string> conformance_names;
};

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

// The registered tuners' factories (one per tuner file).
TunerInfo PsoInfo();
TunerInfo GaInfo();
TunerInfo NloptInfo();
TunerInfo IpoptInfo();
TunerInfo PagmoInfo();

}  // namespace pzt::tune

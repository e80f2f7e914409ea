#include <algorithm>
#include <limits>

#include "pzt/core/errors.hpp"
#include "pzt/core/named_values.hpp"
#include "pzt/tune/tuner.hpp"

namespace pzt::tune {

// The registered tuners: one factory each, defined in the tuner's file.
TunerInfo PsoInfo();
TunerInfo GaInfo();
TunerInfo NloptInfo();
TunerInfo IpoptInfo();
TunerInfo PagmoInfo();

const std::vector<TunerInfo>& TunerRegistry() {
  static const std::vector<TunerInfo> registry = {
      PsoInfo(), GaInfo(), NloptInfo(), IpoptInfo(), PagmoInfo(),
  };
  return registry;
}

std::vector<std::string> TunerNames() {
  std::vector<std::string> names;
  for (const auto& info : TunerRegistry())
    names.push_back(info.has_variants ? info.name + ":ALGO" : info.name);
  return names;
}

namespace {
std::string FamilyOf(const std::string& name) { return name.substr(0, name.find(':')); }
}  // namespace

const TunerInfo& FindTuner(const std::string& name) {
  for (const auto& info : TunerRegistry())
    if (info.name == FamilyOf(name)) return info;
  throw InvalidArgument("unknown tuner '" + name + "'; valid: " + JoinNames(TunerNames()));
}

void RequireNoVariant(const std::string& tuner, const std::string& variant) {
  if (!variant.empty())
    throw InvalidArgument(tuner + " takes no variant, got '" + tuner + ":" + variant + "'");
}

void RequireVariant(const std::string& tuner, const std::string& variant,
                    const std::string& example) {
  if (variant.empty())
    throw InvalidArgument(tuner + " needs an algorithm: " + tuner + ":ALGO, e.g. " + example);
}

std::unique_ptr<Tuner> CreateTuner(const std::string& name, const Parameters& params, long budget,
                                   Parameters* read) {
  if (budget < 0) ThrowViolation("CreateTuner budget", budget, ">= 0 (0 = defaults)");
  const TunerInfo& info = FindTuner(name);
  const size_t colon = name.find(':');
  const std::string variant = colon == std::string::npos ? "" : name.substr(colon + 1);
  Parameters p = params;
  auto tuner = info.make(variant, p, budget);
  if (read) *read = p;
  return tuner;
}

std::vector<std::string> TunerParameterNames(const std::string& name) {
  Parameters probe;
  CreateTuner(name, {}, 0, &probe);
  return {probe.known().begin(), probe.known().end()};
}

std::map<std::string, std::string> TunerParameterValues(const std::string& name,
                                                        const Parameters& params, long budget) {
  Parameters read;
  CreateTuner(name, params, budget, &read);
  return read.used();
}

int RoundsForBudget(long budget, long first, long per_round) {
  if (per_round < 1) ThrowViolation("RoundsForBudget per_round", per_round, ">= 1");
  if (budget <= first) return 0;
  const long rounds = (budget - first + per_round - 1) / per_round;
  return static_cast<int>(std::min<long>(rounds, std::numeric_limits<int>::max() - 1));
}

TuneResult Minimize(const Tuner& tuner, const Problem& problem, const TuneOptions& options,
                    const std::vector<Callback*>& callbacks) {
  Objective objective(problem, options, callbacks);
  for (Callback* c : callbacks) c->OnBegin(problem, options);
  std::mt19937_64 rng(options.seed);
  TunerOutcome outcome;
  try {
    outcome = tuner.Run(objective, options, rng);
  } catch (const StopRequested&) {
    // A tuner that ran into a stop condition mid-iteration: the wrapper knows why.
  }
  TuneResult result = objective.Finish(outcome.termination, outcome.native_code, outcome.message);
  for (Callback* c : callbacks) c->OnEnd(result);
  return result;
}

}  // namespace pzt::tune

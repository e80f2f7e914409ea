#include <algorithm>
#include <limits>

#include "pzt/core/errors.hpp"
#include "pzt/tune/tuner.hpp"

namespace pzt::tune {

const std::vector<TunerInfo>& TunerRegistry() {
  // One line per tuner.
  static const std::vector<TunerInfo> registry = {
      PsoInfo(), GaInfo(), NloptInfo(), IpoptInfo(), PagmoInfo(),
  };
  return registry;
}

std::vector<std::string> TunerNames() {
  std::vector<std::string> names;
  for (const auto& info : TunerRegistry())
    names.push_back(info.conformance_names.size() > 1 ? info.name + ":ALGO" : info.name);
  return names;
}

namespace {
std::string FamilyOf(const std::string& name) { return name.substr(0, name.find(':')); }
}  // namespace

const TunerInfo& FindTuner(const std::string& name) {
  for (const auto& info : TunerRegistry())
    if (info.name == FamilyOf(name)) return info;
  std::string list;
  for (const auto& n : TunerNames()) list += (list.empty() ? "" : ", ") + n;
  throw InvalidArgument("unknown tuner '" + name + "'; valid: " + list);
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

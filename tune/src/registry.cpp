#include <algorithm>

#include "pzt/core/errors.hpp"
#include "pzt/tune/tuner.hpp"

namespace pzt::tune {

const std::vector<TunerInfo>& TunerRegistry() {
  // One line per tuner.
  static const std::vector<TunerInfo> registry = {
      PsoInfo(),
      GaInfo(),
      NloptInfo(),
      IpoptInfo(),
  };
  return registry;
}

std::vector<std::string> TunerNames() {
  std::vector<std::string> names;
  for (const auto& info : TunerRegistry())
    names.push_back(info.conformance_names.size() > 1 ? info.name + ":ALGO" : info.name);
  return names;
}

std::unique_ptr<Tuner> CreateTuner(const std::string& name, const Parameters& params,
                                   Parameters* read) {
  const size_t colon = name.find(':');
  const std::string family = name.substr(0, colon);
  const std::string variant = colon == std::string::npos ? "" : name.substr(colon + 1);
  for (const auto& info : TunerRegistry()) {
    if (info.name != family) continue;
    Parameters p = params;
    auto tuner = info.make(variant, p);
    if (read) *read = p;
    return tuner;
  }
  std::string list;
  for (const auto& n : TunerNames()) list += (list.empty() ? "" : ", ") + n;
  throw InvalidArgument("unknown tuner '" + name + "'; valid: " + list);
}

std::vector<std::string> TunerParameterNames(const std::string& name) {
  Parameters probe;
  CreateTuner(name, probe, &probe);
  return {probe.known().begin(), probe.known().end()};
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

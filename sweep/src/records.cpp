#include "pzt/sweep/records.hpp"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "pzt/core/errors.hpp"
#include "pzt/sweep/stats.hpp"

namespace pzt::sweep {

bool RunKey::operator<(const RunKey& o) const {
  if (tuner != o.tuner) return tuner < o.tuner;
  if (index != o.index) return index < o.index;
  return seed < o.seed;
}

bool RunKey::operator==(const RunKey& o) const {
  return tuner == o.tuner && index == o.index && seed == o.seed;
}

std::string RunKey::Label() const {
  return tuner + " " + IndexName(index) + " seed " + std::to_string(seed);
}

std::string SweepSettings::ToJsonText() const {
  nlohmann::json j;
  j["budget_evaluations"] = budget_evaluations;
  j["base_seed"] = base_seed;
  j["random_starts"] = random_starts;
  j["problem"] = problem.empty() ? nlohmann::json() : nlohmann::json::parse(problem);
  nlohmann::json best = nlohmann::json::object();
  for (const auto& [index, cost] : best_known) best[IndexName(index)] = cost;
  j["best_known"] = best;
  j["tuner_parameters"] =
      tuner_parameters.empty() ? nlohmann::json::object() : nlohmann::json::parse(tuner_parameters);
  return j.dump(2) + "\n";
}

SweepSettings SweepSettings::FromJsonText(const std::string& text, const std::string& file) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    SweepSettings s;
    s.budget_evaluations = j.at("budget_evaluations").get<long>();
    s.base_seed = j.at("base_seed").get<std::uint64_t>();
    s.random_starts = j.at("random_starts").get<bool>();
    s.problem = j.at("problem").is_null() ? "" : j.at("problem").dump();
    // Directories of older versions have none: their tuners ran with the defaults.
    s.tuner_parameters = j.value("tuner_parameters", nlohmann::json::object()).dump();
    // A named copy: items() of the temporary that value() returns would dangle in the loop.
    const nlohmann::json best_known = j.value("best_known", nlohmann::json::object());
    for (const auto& [index, cost] : best_known.items())
      s.best_known[ParseIndexKind(index)] = cost.get<double>();
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, 0, "", std::string("not a sweep.json: ") + e.what());
  }
}

void SweepSettings::RequireSame(const SweepSettings& o, const std::string& where) const {
  auto fail = [&](const std::string& field, const std::string& mine, const std::string& theirs) {
    throw InvalidArgument(where + " was swept with " + field + " = " + theirs + ", not " + mine +
                          "; sweeps with other settings do not mix");
  };
  if (budget_evaluations != o.budget_evaluations)
    fail("budget", std::to_string(budget_evaluations), std::to_string(o.budget_evaluations));
  if (base_seed != o.base_seed)
    fail("base seed", std::to_string(base_seed), std::to_string(o.base_seed));
  if (random_starts != o.random_starts)
    fail("random starts", random_starts ? "on" : "off", o.random_starts ? "on" : "off");
  // Compare the parsed descriptions, so that formatting does not matter.
  const auto parse = [](const std::string& s) {
    return s.empty() ? nlohmann::json() : nlohmann::json::parse(s);
  };
  if (parse(problem) != parse(o.problem))
    throw InvalidArgument(where +
                          " was swept on another objective (plant, loop, scenarios, "
                          "bounds: see its sweep.json); sweeps with other settings do not mix");
  if (best_known != o.best_known)
    throw InvalidArgument(where +
                          " was swept against other best-known costs (another suite "
                          "version?); sweeps with other settings do not mix");
  const nlohmann::json mine = parse(tuner_parameters), theirs = parse(o.tuner_parameters);
  if (mine.is_object() && theirs.is_object())
    for (const auto& [tuner, values] : mine.items())
      if (theirs.contains(tuner) && theirs.at(tuner) != values)
        fail(tuner + "'s hyperparameters", values.dump(), theirs.at(tuner).dump());
}

const std::vector<double>& TargetPrecisions() {
  static const std::vector<double> eps = {1e-1, 1e-2, 1e-3};
  return eps;
}

Targets ComputeTargets(const std::vector<RunRecord>& runs, const BestKnown& best_known) {
  std::map<IndexKind, double> best;
  for (const auto& r : runs) {
    auto it = best.find(r.key.index);
    if (it == best.end() || r.best_cost < it->second) best[r.key.index] = r.best_cost;
  }
  for (auto& [index, value] : best) {
    const auto known = best_known.find(index);
    if (known != best_known.end()) value = std::min(value, known->second);
  }
  Targets targets;
  for (const auto& [index, value] : best)
    for (double eps : TargetPrecisions()) targets[index].push_back(TargetValue(value, eps));
  return targets;
}

std::vector<RunRecord> Canonical(std::vector<RunRecord> runs) {
  std::sort(runs.begin(), runs.end(),
            [](const RunRecord& a, const RunRecord& b) { return a.key < b.key; });
  for (size_t i = 1; i < runs.size(); ++i)
    if (runs[i].key == runs[i - 1].key)
      throw InvalidArgument("run '" + runs[i].key.Label() +
                            "' is recorded twice (overlapping shards?)");
  return runs;
}

}  // namespace pzt::sweep

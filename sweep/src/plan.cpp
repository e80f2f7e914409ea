#include "pzt/sweep/plan.hpp"

#include <algorithm>
#include <cstdio>
#include <random>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "pzt/core/errors.hpp"
#include "pzt/io/parse.hpp"
#include "pzt/tune/tuner.hpp"

namespace pzt::sweep {

namespace {

// splitmix64's finaliser: spreads FNV's weak low bits over the whole word.
std::uint64_t Mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// FNV-1a: std::hash differs between standard libraries.
std::uint64_t Fnv1a(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ULL;
  return Mix(h);
}

}  // namespace

tune::Parameters TunerParameters(const SweepOptions& o, const std::string& tuner) {
  const auto it = o.parameters.find(tuner);
  return it == o.parameters.end() ? tune::Parameters{} : it->second;
}

Shard Shard::Parse(const std::string& text) {
  const size_t slash = text.find('/');
  if (slash == std::string::npos)
    throw InvalidArgument("--shard '" + Printable(text) + "' is not K/N, e.g. 2/8");
  Shard s;
  s.index = static_cast<int>(ToInteger(text.substr(0, slash), "--shard K", 1, INT32_MAX));
  s.count = static_cast<int>(ToInteger(text.substr(slash + 1), "--shard N", 1, INT32_MAX));
  s.Validate();
  return s;
}

void Shard::Validate() const {
  if (count < 1) ThrowViolation("--shard N", count, "N >= 1");
  if (index < 1 || index > count)
    ThrowViolation("--shard K", index, "1 <= K <= N = " + std::to_string(count));
}

void SweepOptions::Validate() const {
  if (tuners.empty()) throw InvalidArgument("SweepOptions::tuners is empty; give --tuners");
  if (indices.empty()) throw InvalidArgument("SweepOptions::indices is empty; give --indices");
  if (std::set<std::string>(tuners.begin(), tuners.end()).size() != tuners.size())
    throw InvalidArgument("SweepOptions::tuners lists a tuner twice");
  if (std::set<IndexKind>(indices.begin(), indices.end()).size() != indices.size())
    throw InvalidArgument("SweepOptions::indices lists an index twice");
  for (const auto& name : tuners) tune::CreateTuner(name);  // unknown names list the valid ones
  if (seeds < 1) ThrowViolation("SweepOptions::seeds", seeds, "seeds >= 1");
  if (threads < 1) ThrowViolation("SweepOptions::threads", threads, "threads >= 1");
  if (jobs < 1) ThrowViolation("SweepOptions::jobs", jobs, "jobs >= 1");
  if (settings.budget_evaluations < 1)
    ThrowViolation("SweepOptions::budget_evaluations", settings.budget_evaluations,
                   "budget_evaluations >= 1");
  for (const auto& [tuner, params] : parameters) {
    if (std::find(tuners.begin(), tuners.end(), tuner) == tuners.end())
      throw InvalidArgument("hyperparameters given for '" + tuner +
                            "', which is not among the sweep's tuners");
    tune::CreateTuner(tuner, params, settings.budget_evaluations);  // names the bad key
  }
  shard.Validate();
}

std::vector<RunKey> Plan(const SweepOptions& o) {
  std::vector<RunKey> plan;
  for (const auto& tuner : o.tuners)
    for (IndexKind index : o.indices)
      for (int seed = 1; seed <= o.seeds; ++seed) plan.push_back({tuner, index, seed});
  std::sort(plan.begin(), plan.end());
  return plan;
}

std::vector<RunKey> ShardPlan(const SweepOptions& o) {
  const std::vector<RunKey> plan = Plan(o);
  std::vector<RunKey> mine;
  for (size_t i = 0; i < plan.size(); ++i)
    if (o.shard.Owns(i)) mine.push_back(plan[i]);
  return mine;
}

std::uint64_t RunSeed(const RunKey& key, std::uint64_t base_seed) {
  return Fnv1a(key.tuner + '\0' + IndexName(key.index) + '\0' + std::to_string(key.seed) + '\0' +
               std::to_string(base_seed));
}

std::vector<double> RandomStart(const tune::Bounds& bounds, std::uint64_t run_seed) {
  // Bits to [0, 1) by hand: std::uniform_real_distribution differs between standard libraries.
  std::mt19937_64 rng(Mix(run_seed ^ 0x5374617274ULL));
  std::vector<double> x;
  for (size_t i = 0; i < bounds.size(); ++i) {
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
    x.push_back(bounds.lower[i] + u * (bounds.upper[i] - bounds.lower[i]));
  }
  return x;
}

std::string TunerParametersJson(const SweepOptions& o) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& tuner : o.tuners)
    j[tuner] =
        tune::TunerParameterValues(tuner, TunerParameters(o, tuner), o.settings.budget_evaluations);
  return j.dump();
}

std::string SweepId(const SweepOptions& o) {
  SweepSettings settings = o.settings;
  settings.tuner_parameters = TunerParametersJson(o);
  nlohmann::json j = nlohmann::json::parse(settings.ToJsonText());
  std::vector<std::string> tuners = o.tuners, indices;
  std::sort(tuners.begin(), tuners.end());
  std::vector<IndexKind> kinds = o.indices;
  std::sort(kinds.begin(), kinds.end());
  for (IndexKind k : kinds) indices.push_back(IndexName(k));
  j["tuners"] = tuners;
  j["indices"] = indices;
  j["seeds"] = o.seeds;
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(Fnv1a(j.dump())));
  return text;
}

}  // namespace pzt::sweep

#pragma once
// What a sweep is before it runs: its options, its runs in canonical order and a shard's part
// of them, every run's seed and start, and the id that names the sweep (sweep.hpp runs it;
// runs_file.hpp checks the rows read back against it).

#include <cstdint>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "pzt/sweep/records.hpp"
#include "pzt/tune/parameters.hpp"
#include "pzt/tune/problem.hpp"

namespace pzt::sweep {

// Slice K of N (1-based): the runs whose position in the canonical plan is K - 1 modulo N, so
// that every slice gets a similar mix of tuners and indices.
struct Shard {
  int index = 1;                                // K, 1 <= K <= count
  int count = 1;                                // N >= 1
  static Shard Parse(const std::string& text);  // "K/N"; errors name --shard
  void Validate() const;
  bool Owns(size_t position) const { return static_cast<int>(position % count) == index - 1; }
};

struct SweepOptions {
  std::vector<std::string> tuners = {"pso", "ga"};  // registry names, no duplicates
  std::vector<IndexKind> indices = {IndexKind::kIAE};
  int seeds = 10;   // runs per (tuner, index), >= 1
  int threads = 1;  // TuneOptions::threads of every run (results do not depend on it), >= 1
  int jobs = 1;     // runs at once (results do not depend on it), >= 1
  // Hyperparameters per tuner name ("pso" -> swarm_size=40); the rest are the tuner's
  // defaults, with its loop length sized to the budget (TunerInfo::make).
  std::map<std::string, tune::Parameters> parameters;
  Shard shard;
  SweepSettings settings;
  std::ostream* progress = nullptr;  // a line per run (stderr in the CLI); nullptr = silent
  void Validate() const;
};

// The whole sweep in canonical order (RunKey::operator<), and this shard's part of it.
std::vector<RunKey> Plan(const SweepOptions& options);
std::vector<RunKey> ShardPlan(const SweepOptions& options);

// TuneOptions::seed of a run: a hash of (tuner, index, seed, base seed), the same on every
// machine and independent of which other runs the sweep holds.
std::uint64_t RunSeed(const RunKey& key, std::uint64_t base_seed);

// The hyperparameters every tuner of the sweep runs with, as JSON text
// {"pso": {"iterations": "20", ...}, ...}; SweepSettings::tuner_parameters.
std::string TunerParametersJson(const SweepOptions& options);

// The sweep id: a hash (16 hex digits) of everything that decides the runs and their results:
// the settings (budget, base seed, starts, objective, hyperparameters), tuners, indices and
// seeds. Not the shard, not the jobs or threads.
std::string SweepId(const SweepOptions& options);

// Start of a local tuner's run (with random_starts): uniform in the bounds from run_seed.
std::vector<double> RandomStart(const tune::Bounds& bounds, std::uint64_t run_seed);

// The hyperparameters `tuner` runs with in the sweep (SweepOptions::parameters; none given:
// the tuner's defaults).
tune::Parameters TunerParameters(const SweepOptions& options, const std::string& tuner);

}  // namespace pzt::sweep

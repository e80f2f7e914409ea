#pragma once
// One tuner run of a sweep, its runs.csv row, and the settings every run of a directory
// shares (sweep.json). runs.csv is the sweep's whole state: resume and merge read it back,
// and every derived figure (targets, ERT, plots) is recomputed from it.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "pzt/core/indices.hpp"
#include "pzt/tune/options.hpp"

namespace pzt::sweep {

struct RunKey {
  std::string tuner;  // registry name, "nlopt:LN_BOBYQA"
  IndexKind index = IndexKind::kIAE;
  int seed = 1;  // replicate number, 1..seeds
  // Canonical order of runs.csv: tuner name, index in enum order, seed.
  bool operator<(const RunKey& other) const;
  bool operator==(const RunKey& other) const;
  std::string Label() const;  // "pso ITAE seed 3"
};

struct RunRecord {
  RunKey key;
  std::uint64_t run_seed = 0;  // TuneOptions::seed of the run, derived from key
  double best_cost = 0.0;      // penalised, as the tuner saw it
  std::vector<double> gains;   // best point
  long evaluations = 0;        // used, <= budget
  double wall_time_s = 0.0;
  std::string termination;  // TerminationName
  int native_code = 0;
  std::vector<tune::HistoryPoint> history;  // one point per improvement
};

// Best cost known per index (a suite's record, datasets/suites): targets are measured from
// it, or from the best run when a run beats it, so that they do not depend on one sweep.
using BestKnown = std::map<IndexKind, double>;

// What every run of one directory shares; resume and merge refuse directories that differ.
struct SweepSettings {
  long budget_evaluations = 400;  // per run, > 0
  std::uint64_t base_seed = 1;    // mixed into every run seed
  bool random_starts = true;      // local tuners start at a seeded uniform point in the bounds
  std::string problem;            // the caller's description of the objective (JSON text)
  // {"tuner": {"key": "value", ...}}: each tuner's hyperparameters (JSON text). Resume
  // refuses a tuner already in the directory with other values; new tuners may join.
  std::string tuner_parameters;
  BestKnown best_known;  // empty: targets from the runs alone
  std::string ToJsonText() const;
  static SweepSettings FromJsonText(const std::string& text, const std::string& file);
  // Throws InvalidArgument naming the first field that differs.
  void RequireSame(const SweepSettings& other, const std::string& where) const;
};

// Precisions eps of the targets best (1 + eps): 1e-1, 1e-2, 1e-3.
const std::vector<double>& TargetPrecisions();
// Per index: the target values for TargetPrecisions(), from the best cost of any run or the
// best known cost, whichever is lower.
using Targets = std::map<IndexKind, std::vector<double>>;
Targets ComputeTargets(const std::vector<RunRecord>& runs, const BestKnown& best_known = {});

// runs.csv text in canonical order: one column per gain, named `gain_names` (the problem's
// parameter_names(); empty: gain_1, gain_2, ...), and the evaluations each run needed for each
// target (empty when not reached). Floats round-trip exactly; only wall_time_s is not
// reproducible. The histories go to histories.csv beside it (HistoriesCsv).
std::string RunsCsv(std::vector<RunRecord> runs, const BestKnown& best_known = {},
                    const std::vector<std::string>& gain_names = {});
// histories.csv text: one row per improvement of each run (long format: tuner, index, seed,
// run_seed, evaluation, best_cost), runs in canonical order.
std::string HistoriesCsv(std::vector<RunRecord> runs);
// The histories file of a runs file: DIR/runs.csv -> DIR/histories.csv (NAME.runs.csv ->
// NAME.histories.csv).
std::string HistoriesPath(const std::string& runs_path);
// Both files, each atomically; histories.csv first, so that every row of runs.csv has its
// history (a run whose history is missing is damaged, and redone).
void WriteRunsFiles(const std::string& runs_path, const std::vector<RunRecord>& runs,
                    const BestKnown& best_known, const std::vector<std::string>& gain_names);

// A row of runs.csv that does not read back whole: a cell cut mid-number, junk appended, a
// missing cell, a history (histories.csv) missing, damaged or not ending at best_cost. Never
// kept: a resumed sweep runs it again.
struct DamagedRow {
  int line = 0;         // 1-based line in runs.csv (0: a line of histories.csv, in `problem`)
  std::string problem;  // names the column, quotes the cell
};

// Rows of a runs.csv and their histories (HistoriesPath; the derived target columns are
// ignored); no file gives no rows. Also reads the runs.csv bench wrote before histories.csv (gains
// as one space-separated cell, the history as EVALS:BEST items in its last cell, no histories.csv);
// the next write rewrites such a directory in the tidy form. Every cell is read whole
// (ParseDouble), so "0.3x" or a row cut short is damage, not 0.3. Damaged rows throw
// InputError naming the file, line and field, or, with `damaged`, are left out and listed
// there. A header without the columns always throws. `gain_names`: the gain columns' names
// as the header gives them.
std::vector<RunRecord> ReadRunsCsv(const std::string& path,
                                   std::vector<DamagedRow>* damaged = nullptr,
                                   std::vector<std::string>* gain_names = nullptr);

// Sorted, with one record per key; a key recorded twice throws InvalidArgument naming it.
std::vector<RunRecord> Canonical(std::vector<RunRecord> runs);

}  // namespace pzt::sweep

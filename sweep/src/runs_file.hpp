#pragma once
// The runs.csv of a sweep directory as several `pzt bench` processes share it: a lock held
// while the file is read, merged and rewritten (two sweeps into one directory lose no runs),
// and the checks every row read back must pass to be kept (a hand-edited or damaged row is
// rerun, not summarised).

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "pzt/sweep/plan.hpp"
#include "pzt/sweep/records.hpp"
#include "pzt/tune/problem.hpp"

namespace pzt::sweep {

// Why `r` cannot be a run made by this sweep's settings, or "": an unregistered tuner, a
// run_seed that is not RunSeed(key, base seed), evaluations outside 1..budget, an unknown
// termination or "budget" short of the budget, a history that does not end at best_cost or
// does not improve, and with `problem` gains of another dimension or outside its bounds, and
// with `reevaluate` a best_cost that is not the problem's cost of the gains (one evaluation).
std::string RowProblem(const RunRecord& r, const SweepOptions& o, const tune::Problem* problem,
                       bool reevaluate = false);

// Whether a kept row enters this sweep's summary: rows of other tuners or indices do (a tuner
// added to a finished sweep by rerunning with it alone), a seed beyond --seeds of a swept tuner
// and index does not (it stays in runs.csv).
bool InSummary(const RunKey& key, const SweepOptions& o);

// The rows of a directory's runs.csv that pass RowProblem: those of the summary, and the others
// (InSummary: seeds beyond --seeds, kept in runs.csv). Rows that fail are damaged: dropped and,
// in this shard, rerun.
struct DirectoryRuns {
  std::vector<RunRecord> ours, others;
  std::vector<DamagedRow> damaged;
};

// `reevaluate`: each row's gains are evaluated once (RowProblem), on the first read of a sweep.
DirectoryRuns ReadCheckedRuns(const std::string& file, const SweepOptions& o,
                              const std::map<IndexKind, std::unique_ptr<tune::Problem>>& problems,
                              bool reevaluate = false);

// An exclusive flock on DIR/.pzt-bench.lock while alive (blocks until other holders let go).
class DirectoryLock {
 public:
  explicit DirectoryLock(const std::string& dir);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace pzt::sweep

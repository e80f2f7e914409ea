#pragma once
// What a sweep's runs say, per tuner and index: final costs, success rates and ERT for the
// targets, and the curves of the plots. Everything is a function of the runs alone, so a
// merged set of shards gives the same figures as one run of the whole sweep.

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "pzt/sweep/records.hpp"

namespace pzt::sweep {

struct SummaryRow {
  std::string tuner;
  IndexKind index = IndexKind::kIAE;
  int runs = 0;
  double median_cost = 0.0, q25_cost = 0.0, q75_cost = 0.0;  // of the final best cost
  std::vector<double> success_rate;                          // per TargetPrecisions(), in [0, 1]
  std::vector<double> ert_evaluations;  // per TargetPrecisions(); +infinity without success
  double median_evaluations = 0.0;      // used per run
  double median_wall_time_s = 0.0;      // per run
  double iqr_cost() const { return q75_cost - q25_cost; }
};

using GroupKey = std::pair<std::string, IndexKind>;  // (tuner, index)
std::map<GroupKey, std::vector<const RunRecord*>> GroupRuns(const std::vector<RunRecord>& runs);

// One row per (tuner, index), in canonical order.
std::vector<SummaryRow> Summarize(const std::vector<RunRecord>& runs,
                                  const BestKnown& best_known = {});

std::string SummaryCsv(const std::vector<SummaryRow>& rows);
// report.md: settings, targets, the comparison table and the plots (when written).
// Runs whose tuner reported "converged" (its own tolerance met) with a best cost short of the
// loosest target, best (1 + 1e-1): a local minimum or a flat stretch taken for the optimum.
// report.md and designs.csv flag them.
std::vector<const RunRecord*> ConvergedFarFromBest(const std::vector<RunRecord>& runs,
                                                   const BestKnown& best_known);

// The best run of each index (lowest best cost; the first in canonical order on a tie).
std::map<IndexKind, const RunRecord*> BestRuns(const std::vector<RunRecord>& runs);

std::string ReportMarkdown(const std::vector<RunRecord>& runs, const SweepSettings& settings,
                           const std::vector<std::string>& plot_files);

// Quartiles over runs of the best-so-far cost after e = 1..budget evaluations (runs that ended
// early keep their final value). Entries are +infinity while fewer than the quartile's share
// of the runs has evaluated anything.
struct ConvergenceBand {
  std::vector<double> evaluations, q25, median, q75;
};
ConvergenceBand Convergence(const std::vector<const RunRecord*>& runs, long budget);

// Runtime ECDF (COCO): the fraction of (run, target) pairs whose target the run had reached
// after e = 1..budget evaluations, over the targets of each run's index.
std::vector<double> RuntimeEcdf(const std::vector<const RunRecord*>& runs, const Targets& targets,
                                long budget);

// The lowest cost of index's runs, or its best known value when lower (+infinity: neither).
double BestCost(const std::vector<RunRecord>& runs, IndexKind index, const BestKnown& best_known);
// The tuners of the runs, in the order they first appear.
std::vector<std::string> TunersOf(const std::vector<RunRecord>& runs);

}  // namespace pzt::sweep

#include "pzt/sweep/summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "pzt/sweep/stats.hpp"

namespace pzt::sweep {

namespace {

std::string Number(double v, const char* format = "%.6g") {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char text[32];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

std::string EpsName(double eps) { return Number(eps, "%.0e"); }

std::vector<double> Values(const std::vector<const RunRecord*>& runs, double RunRecord::*field) {
  std::vector<double> v;
  for (const RunRecord* r : runs) v.push_back(r->*field);
  return v;
}

SummaryRow SummarizeGroup(const GroupKey& key, const std::vector<const RunRecord*>& runs,
                          const std::vector<double>& targets) {
  SummaryRow row;
  row.tuner = key.first;
  row.index = key.second;
  row.runs = static_cast<int>(runs.size());
  const std::vector<double> costs = Values(runs, &RunRecord::best_cost);
  row.median_cost = Quantile(costs, 0.5);
  row.q25_cost = Quantile(costs, 0.25);
  row.q75_cost = Quantile(costs, 0.75);
  row.median_wall_time_s = Quantile(Values(runs, &RunRecord::wall_time_s), 0.5);
  std::vector<double> used;
  for (const RunRecord* r : runs) used.push_back(static_cast<double>(r->evaluations));
  row.median_evaluations = Quantile(used, 0.5);
  for (double target : targets) {
    std::vector<Attempt> attempts;
    for (const RunRecord* r : runs)
      attempts.push_back({EvaluationsToReach(r->history, target), r->evaluations});
    row.success_rate.push_back(SuccessRate(attempts));
    row.ert_evaluations.push_back(ExpectedRunningTime(attempts));
  }
  return row;
}

void TargetsTable(std::ostringstream& md, const std::vector<RunRecord>& runs,
                  const Targets& targets, const BestKnown& best_known) {
  md << "| index | best known | best of these runs | found by |";
  for (double eps : TargetPrecisions()) md << " target " << EpsName(eps) << " |";
  md << "\n|---|---|---|---|";
  for (size_t i = 0; i < TargetPrecisions().size(); ++i) md << "---|";
  md << "\n";
  for (const auto& [index, values] : targets) {
    const RunRecord* best = nullptr;
    for (const auto& r : runs)
      if (r.key.index == index && (!best || r.best_cost < best->best_cost)) best = &r;
    const auto known = best_known.find(index);
    md << "| " << IndexName(index) << " | "
       << (known == best_known.end() ? "-" : Number(known->second, "%.8g")) << " | "
       << Number(best->best_cost, "%.8g") << " | " << best->key.tuner << " seed " << best->key.seed
       << " |";
    for (double v : values) md << " " << Number(v, "%.8g") << " |";
    md << "\n";
  }
}

void ComparisonTable(std::ostringstream& md, const std::vector<SummaryRow>& rows) {
  md << "| tuner | index | runs | median cost | IQR |";
  for (double eps : TargetPrecisions()) md << " success " << EpsName(eps) << " |";
  for (double eps : TargetPrecisions()) md << " ERT " << EpsName(eps) << " |";
  md << " median evals | median wall [s] |\n|---|---|---|---|---|";
  for (size_t i = 0; i < 2 * TargetPrecisions().size() + 2; ++i) md << "---|";
  md << "\n";
  for (const auto& r : rows) {
    md << "| " << r.tuner << " | " << IndexName(r.index) << " | " << r.runs << " | "
       << Number(r.median_cost) << " | " << Number(r.iqr_cost(), "%.3g") << " |";
    for (double s : r.success_rate) md << " " << Number(100.0 * s, "%.0f") << "% |";
    for (double e : r.ert_evaluations)
      md << " " << (std::isinf(e) ? "-" : Number(e, "%.0f")) << " |";
    md << " " << Number(r.median_evaluations, "%.0f") << " | "
       << Number(r.median_wall_time_s, "%.3g") << " |\n";
  }
}

}  // namespace

std::map<GroupKey, std::vector<const RunRecord*>> GroupRuns(const std::vector<RunRecord>& runs) {
  std::map<GroupKey, std::vector<const RunRecord*>> groups;
  for (const auto& r : runs) groups[{r.key.tuner, r.key.index}].push_back(&r);
  return groups;
}

std::vector<SummaryRow> Summarize(const std::vector<RunRecord>& runs, const BestKnown& best_known) {
  const Targets targets = ComputeTargets(runs, best_known);
  std::vector<SummaryRow> rows;
  for (const auto& [key, group] : GroupRuns(runs))
    rows.push_back(SummarizeGroup(key, group, targets.at(key.second)));
  return rows;
}

std::string SummaryCsv(const std::vector<SummaryRow>& rows) {
  std::ostringstream out;
  out << "tuner,index,runs,median_cost,q25_cost,q75_cost,iqr_cost";
  for (double eps : TargetPrecisions()) out << ",success_rate_eps_" << EpsName(eps);
  for (double eps : TargetPrecisions()) out << ",ert_evaluations_eps_" << EpsName(eps);
  out << ",median_evaluations,median_wall_time_s\n";
  for (const auto& r : rows) {
    out << r.tuner << "," << IndexName(r.index) << "," << r.runs << ","
        << Number(r.median_cost, "%.17g") << "," << Number(r.q25_cost, "%.17g") << ","
        << Number(r.q75_cost, "%.17g") << "," << Number(r.iqr_cost(), "%.17g");
    for (double s : r.success_rate) out << "," << Number(s, "%.17g");
    for (double e : r.ert_evaluations) out << "," << Number(e, "%.17g");
    out << "," << Number(r.median_evaluations, "%.17g") << ","
        << Number(r.median_wall_time_s, "%.6g") << "\n";
  }
  return out.str();
}

std::string ReportMarkdown(const std::vector<RunRecord>& runs, const SweepSettings& settings,
                           const std::vector<std::string>& plot_files) {
  std::ostringstream md;
  md << "# Tuner comparison\n\n"
     << runs.size() << " runs, budget " << settings.budget_evaluations
     << " objective evaluations per run (counted by the tuners' shared wrapper), base seed "
     << settings.base_seed << ", local tuners start "
     << (settings.random_starts ? "at a seeded uniform point in the bounds"
                                : "at the centre of the bounds")
     << ".\n\n## Targets\n\nPer index: the best known cost (when the suite records one) or "
        "the best cost of any run, whichever is lower, times (1 + eps).\n\n";
  TargetsTable(md, runs, ComputeTargets(runs, settings.best_known), settings.best_known);
  for (const auto& [index, known] : settings.best_known)
    for (const auto& r : runs)
      if (r.key.index == index && r.best_cost < known - 1e-12 * std::fabs(known)) {
        md << "\n**New best:** " << r.key.Label() << " reached " << Number(r.best_cost, "%.10g")
           << " < best known " << Number(known, "%.10g")
           << ": update best_known in the suite file (and its version).\n";
        break;
      }
  md << "\n## Results\n\nCost: final best cost per run (median and interquartile range). "
        "Success: share of the runs that reached the target within the budget. ERT "
        "(expected running time, COCO): evaluations of all runs, each counted until it reached "
        "the target or in full, divided by the number of successes; '-' without success.\n\n";
  ComparisonTable(md, Summarize(runs, settings.best_known));
  const std::vector<const RunRecord*> far = ConvergedFarFromBest(runs, settings.best_known);
  if (!far.empty()) {
    md << "\n## Converged far from the best\n\nThese runs stopped on their tuner's own "
          "tolerance (termination \"converged\") with a cost beyond the loosest target, best "
          "(1 + 1e-1): a local minimum or a flat stretch, not the optimum. Their termination "
          "says the tuner stopped, not that it found the best design.\n\n"
          "| run | cost | best of the index | ratio |\n|---|---|---|---|\n";
    const std::map<IndexKind, const RunRecord*> best = BestRuns(runs);
    for (const RunRecord* r : far) {
      const double b = best.at(r->key.index)->best_cost;
      md << "| " << r->key.Label() << " | " << Number(r->best_cost, "%.6g") << " | "
         << Number(b, "%.6g") << " | " << Number(r->best_cost / b, "%.3g") << " |\n";
    }
  }
  if (!plot_files.empty()) md << "\n## Plots\n\n";
  for (const auto& f : plot_files) md << "![" << f << "](" << f << ")\n\n";
  md << "\nSettings: sweep.json. Every run: runs.csv (a column per gain); its history: "
        "histories.csv (the best-so-far cost at each improvement).\n";
  return md.str();
}

std::vector<const RunRecord*> ConvergedFarFromBest(const std::vector<RunRecord>& runs,
                                                   const BestKnown& best_known) {
  const Targets targets = ComputeTargets(runs, best_known);
  std::vector<const RunRecord*> far;
  for (const RunRecord& r : runs)
    if (r.termination == "converged" && r.best_cost > targets.at(r.key.index).front())
      far.push_back(&r);
  return far;
}

std::map<IndexKind, const RunRecord*> BestRuns(const std::vector<RunRecord>& runs) {
  std::map<IndexKind, const RunRecord*> best;
  for (const RunRecord& r : runs) {
    auto it = best.find(r.key.index);
    if (it == best.end() || r.best_cost < it->second->best_cost) best[r.key.index] = &r;
  }
  return best;
}

ConvergenceBand Convergence(const std::vector<const RunRecord*>& runs, long budget) {
  ConvergenceBand band;
  std::vector<double> at(runs.size());
  for (long e = 1; e <= budget; ++e) {
    for (size_t i = 0; i < runs.size(); ++i) at[i] = BestSoFar(runs[i]->history, e);
    band.evaluations.push_back(static_cast<double>(e));
    band.q25.push_back(Quantile(at, 0.25));
    band.median.push_back(Quantile(at, 0.5));
    band.q75.push_back(Quantile(at, 0.75));
  }
  return band;
}

std::vector<double> RuntimeEcdf(const std::vector<const RunRecord*>& runs, const Targets& targets,
                                long budget) {
  std::vector<long> reached_at(static_cast<size_t>(budget) + 1, 0);
  long pairs = 0;
  for (const RunRecord* r : runs) {
    for (double target : targets.at(r->key.index)) {
      ++pairs;
      const long e = EvaluationsToReach(r->history, target);
      if (e >= 1 && e <= budget) ++reached_at[static_cast<size_t>(e)];
    }
  }
  std::vector<double> ecdf;
  long reached = 0;
  for (long e = 1; e <= budget; ++e) {
    reached += reached_at[static_cast<size_t>(e)];
    ecdf.push_back(pairs == 0 ? 0.0 : static_cast<double>(reached) / static_cast<double>(pairs));
  }
  return ecdf;
}

double BestCost(const std::vector<RunRecord>& runs, IndexKind index, const BestKnown& best_known) {
  const auto known = best_known.find(index);
  double best = known == best_known.end() ? std::numeric_limits<double>::infinity() : known->second;
  for (const auto& r : runs)
    if (r.key.index == index) best = std::min(best, r.best_cost);
  return best;
}

std::vector<std::string> TunersOf(const std::vector<RunRecord>& runs) {
  std::vector<std::string> tuners;
  for (const auto& r : runs)
    if (std::find(tuners.begin(), tuners.end(), r.key.tuner) == tuners.end())
      tuners.push_back(r.key.tuner);
  return tuners;
}

}  // namespace pzt::sweep

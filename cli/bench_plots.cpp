// The plots of pzt bench (bench.hpp, WriteBenchPlots): what the sweep's runs say
// (pzt::sweep's summary: convergence bands, runtime ECDFs), drawn through plot.hpp.

#include <algorithm>
#include <cmath>
#include <iostream>

#include "bench.hpp"
#include "plot.hpp"
#include "pzt/sweep/summary.hpp"

namespace pzt::cli {

namespace {

const char* Colour(size_t i) {
  static const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                  "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};
  return colours[i % (sizeof colours / sizeof colours[0])];
}

// Floor of the relative gap in the plots: the best run itself has gap 0.
constexpr double kGapFloor = 1e-10;

// log10 of the relative gap of a cost to the best cost of any run (COCO's f - f_opt): costs
// differ by fractions of a per cent near the optimum, which a plain log scale hides.
double LogGap(double cost, double best) {
  const double scale = best != 0.0 ? std::fabs(best) : 1.0;
  return std::log10(std::max((cost - best) / scale, kGapFloor));
}

// Median line and quartile band of the gap of the best-so-far cost; stretches before every
// quartile is finite (no evaluation yet) are left out.
void AddBand(Panel* panel, const std::string& tuner, const sweep::ConvergenceBand& band,
             double best, const char* colour) {
  Series polygon{"",
                 {},
                 {},
                 std::string("filledcurves closed fs transparent solid 0.15 "
                             "noborder lc rgb '") +
                     colour + "'"};
  Series median{tuner, {}, {}, std::string("lines lw 2 lc rgb '") + colour + "'"};
  std::vector<size_t> kept;
  for (size_t i = 0; i < band.evaluations.size(); ++i)
    if (std::isfinite(band.q75[i])) kept.push_back(i);
  for (size_t i : kept) {
    median.x.push_back(band.evaluations[i]);
    median.y.push_back(LogGap(band.median[i], best));
    polygon.x.push_back(band.evaluations[i]);
    polygon.y.push_back(LogGap(band.q25[i], best));
  }
  for (auto it = kept.rbegin(); it != kept.rend(); ++it) {
    polygon.x.push_back(band.evaluations[*it]);
    polygon.y.push_back(LogGap(band.q75[*it], best));
  }
  if (kept.empty()) return;
  panel->series.push_back(polygon);
  panel->series.push_back(median);
}

}  // namespace

std::vector<std::string> WriteBenchPlots(const std::string& dir,
                                         const std::vector<sweep::RunRecord>& runs,
                                         const sweep::SweepSettings& settings) {
  const long budget = settings.budget_evaluations;
  if (!GnuplotAvailable()) {
    std::cerr << "pzt: warning: gnuplot is not installed, no plots (apt-get install "
                 "gnuplot-nox)\n";
    return {};
  }
  const auto groups = sweep::GroupRuns(runs);
  const sweep::Targets targets = sweep::ComputeTargets(runs, settings.best_known);
  const std::vector<std::string> tuners = sweep::TunersOf(runs);
  std::vector<Panel> convergence, ecdf;
  std::vector<double> evaluations;
  for (long e = 1; e <= budget; ++e) evaluations.push_back(static_cast<double>(e));
  for (const auto& [index, values] : targets) {
    const double best = sweep::BestCost(runs, index, settings.best_known);
    Panel c{IndexName(index) + ": median and quartiles over seeds",
            "evaluations",
            "log10 (best so far - best of all runs) / best",
            {}};
    Panel f{IndexName(index) + ": targets best x (1 + 1e-1, 1e-2, 1e-3) reached",
            "evaluations",
            "fraction of (run, target) pairs",
            {}};
    for (size_t t = 0; t < tuners.size(); ++t) {
      const auto it = groups.find({tuners[t], index});
      if (it == groups.end()) continue;
      AddBand(&c, tuners[t], sweep::Convergence(it->second, budget), best, Colour(t));
      f.series.push_back({tuners[t], evaluations, sweep::RuntimeEcdf(it->second, targets, budget),
                          std::string("steps lw 2 lc rgb '") + Colour(t) + "'"});
    }
    convergence.push_back(c);
    ecdf.push_back(f);
  }
  Panel all{"all indices", "evaluations", "fraction of (run, target) pairs", {}};
  for (size_t t = 0; t < tuners.size(); ++t) {
    std::vector<const sweep::RunRecord*> mine;
    for (const auto& r : runs)
      if (r.key.tuner == tuners[t]) mine.push_back(&r);
    all.series.push_back({tuners[t], evaluations, sweep::RuntimeEcdf(mine, targets, budget),
                          std::string("steps lw 2 lc rgb '") + Colour(t) + "'"});
  }
  if (ecdf.size() > 1) ecdf.push_back(all);
  const int columns = convergence.size() > 1 ? 2 : 1;
  WritePng(dir + "/convergence.png", convergence, columns);
  WritePng(dir + "/ecdf.png", ecdf, ecdf.size() > 1 ? 2 : 1);
  return {"convergence.png", "ecdf.png"};
}

}  // namespace pzt::cli

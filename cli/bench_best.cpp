// pzt bench hands over its winners: DIR/best_INDEX.gains.json for the best run of every index,
// in the gains file `pzt tune` writes, so that simulate --gains, tune --gains and export read
// it; and the runs whose tuner reported "converged" far from that best are flagged.

#include <iostream>

#include <nlohmann/json.hpp>

#include "bench.hpp"
#include "pzt/sweep/summary.hpp"
#include "pzt/tune/gains_file.hpp"

namespace pzt::cli {

std::vector<std::string> WriteBestGains(const std::string& dir,
                                        const std::vector<sweep::RunRecord>& runs,
                                        const BestGainsContext& context) {
  std::vector<std::string> files;
  for (const auto& [index, r] : sweep::BestRuns(runs)) {
    if (r->gains.size() < 3) continue;  // kept rows are checked against the problem's dimension
    GainsFile g;
    g.gains = {r->gains[0], r->gains[1], r->gains[2]};
    g.controller = context.controller_of(*r);
    g.has_plant = g.has_observer_model = true;
    g.plant = context.base.plant;
    g.observer_model = context.base.model;
    // As `pzt tune` records it: a continuous loop starts h = 0 at its first command.
    g.initial_state = context.target.active() ? context.target.initial_state : "first-command";
    g.target = TargetToJson(context.target);
    size_t of_index = 0;
    for (const auto& other : runs) of_index += other.key.index == index;
    g.tuning = {{"index", IndexName(index)},
                {"cost", r->best_cost},
                {"tuner", r->key.tuner},
                {"seed", r->run_seed},
                {"budget", context.budget},
                {"evaluations", r->evaluations},
                {"termination", r->termination},
                {"bench_run", r->key.Label()},
                {"from", "pzt bench " + dir + ": the best of " + std::to_string(of_index) +
                             " runs of this index (runs.csv)"}};
    const std::string file = "best_" + IndexName(index) + ".gains.json";
    WriteGainsFile(dir + "/" + file, g);
    files.push_back(file);
  }
  return files;
}

void WarnConvergedFarFromBest(const std::vector<sweep::RunRecord>& runs,
                              const sweep::BestKnown& best_known) {
  const auto far = sweep::ConvergedFarFromBest(runs, best_known);
  if (far.empty()) return;
  std::cerr << "pzt bench: warning: " << far.size()
            << " run(s) report \"converged\" with a cost beyond best (1 + 1e-1), e.g. "
            << far.front()->key.Label()
            << ": their tuner stopped at a local minimum (report.md, designs.csv)\n";
}

}  // namespace pzt::cli

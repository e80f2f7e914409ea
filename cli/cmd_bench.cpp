// pzt bench: tuners against one another at equal budgets of objective evaluations, many
// seeded runs each (COCO style); `pzt bench merge` combines shard directories. The sweep
// itself is pzt::sweep (sweep/); the plots live here because they go through plot.hpp.

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <thread>

#include "bench.hpp"
#include "commands.hpp"
#include "plot.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/table.hpp"
#include "pzt/sweep/summary.hpp"
#include "pzt/sweep/sweep.hpp"
#include "pzt/tune/observer_pid_problem.hpp"
#include "tune_options.hpp"

namespace pzt::cli {

namespace {

struct MergeArgs {
  std::vector<std::string> dirs;
  std::string out_dir;
  bool no_plots = false;
};

// What makes two sweeps comparable, for sweep.json: everything of the objective but the index.
nlohmann::json ProblemJson(const ObjectiveArgs& a, const LoopSpec<double>& base,
                           const tune::PidObjectiveOptions& o, const tune::Bounds& bounds,
                           const std::string& observer_pole_range, const TargetArgs& target) {
  nlohmann::json j;
  if (target.active()) j["target"] = TargetToJson(target);
  if (!observer_pole_range.empty()) j["tuned_observer_pole_range_rad_per_s"] = observer_pole_range;
  j["plant"] = StageToJson(base.plant);
  j["model"] = StageToJson(base.model);
  j["controller"] = ControllerToJson(base.controller);
  nlohmann::json scenarios = nlohmann::json::array();
  for (const auto& s : o.scenarios) scenarios.push_back(s.ToJson());
  j["scenarios"] = scenarios;
  j["error_unit"] = ErrorUnitName(o.error_unit);
  j["itse_plus_ae_weights"] = {o.weights.itse, o.weights.iae};
  j["bounds"] = BoundsToJson(bounds);
  j["max_overshoot_pct"] =
      std::isfinite(o.max_overshoot_pct) ? nlohmann::json(o.max_overshoot_pct) : nlohmann::json();
  j["overshoot_penalty_per_pct"] = o.overshoot_penalty_per_pct;
  j["robust"] = RobustJson(a);
  j["integrator"] = {
      {"method", a.loop.integrator}, {"tolerance", a.loop.tolerance}, {"step_s", a.loop.step_s}};
  return j;
}

// designs.csv: what a controls engineer reads beside the index, for every run's best point:
// the raw index, the overshoot and the stability margins of the continuous loop with those
// gains on the nominal plant, linearised at the final state (docs/tune.md#stability-margins),
// and whether the run reported "converged" far from the best (sweep::ConvergedFarFromBest);
// for --target and --robust problems that is the continuous design the run's cost stands for.
void WriteDesigns(
    const std::string& dir, const std::vector<sweep::RunRecord>& runs,
    const sweep::BestKnown& best_known,
    const std::function<tune::PidAnalysis(IndexKind, const std::vector<double>&)>& analyse) {
  std::ostringstream csv;
  csv << "tuner,index,seed,best_cost,continuous_raw_cost,continuous_overshoot_pct,phase_margin_deg,"
         "gain_margin_dB,"
         "sensitivity_peak,bandwidth_rad_per_s,closed_loop_stable,saturated_at_end,"
         "converged_far_from_best\n";
  csv << std::setprecision(10);
  const auto cell = [](double v) {
    std::ostringstream out;
    if (std::isfinite(v)) out << std::setprecision(10) << v;
    return out.str();  // empty: not finite (no crossing, or none)
  };
  const auto far = sweep::ConvergedFarFromBest(runs, best_known);
  for (const auto& r : runs) {
    const tune::PidAnalysis a = analyse(r.key.index, r.gains);
    const bool far_from_best = std::find(far.begin(), far.end(), &r) != far.end();
    const tune::LoopMargins& m = a.margins;
    csv << r.key.tuner << "," << IndexName(r.key.index) << "," << r.key.seed << ","
        << cell(r.best_cost) << "," << cell(a.raw_cost) << "," << cell(a.overshoot_pct) << ","
        << (a.has_margins
                ? cell(m.phase_margin_deg) + "," + cell(m.gain_margin_dB()) + "," +
                      cell(m.sensitivity_peak) + "," + cell(m.bandwidth_rad_per_s) + "," +
                      (m.closed_loop_stable ? "yes" : "no") + "," + (m.saturated ? "yes" : "no")
                : std::string(",,,,,"))
        << "," << (far_from_best ? "yes" : "no") << "\n";
  }
  WriteFileAtomically(dir + "/designs.csv", csv.str());
}

std::string TunerList() {
  std::string names;
  for (const auto& n : tune::TunerNames()) names += (names.empty() ? "" : ", ") + n;
  return names;
}

void Finish(const std::string& dir, const std::vector<sweep::RunRecord>& runs,
            const sweep::SweepSettings& settings, bool no_plots) {
  std::vector<std::string> plots;
  try {
    if (!no_plots && !runs.empty()) plots = WriteBenchPlots(dir, runs, settings);
  } catch (const InvalidArgument& e) {
    // The runs are safe in runs.csv; a failed picture should not hide the tables.
    std::cerr << "pzt: warning: no plots: " << e.what() << "\n";
  }
  sweep::WriteResults(dir, runs, settings, plots);
  std::cout << runs.size() << " runs in " << dir
            << ": runs.csv, histories.csv, summary.csv, report.md";
  for (const auto& p : plots) std::cout << ", " << p;
  std::cout << "\n";
}

// --param TUNER:key=value: TUNER is a tuner of the sweep ("nlopt:LN_BOBYQA") or a family
// ("nlopt", every nlopt tuner of the sweep); the last ':' before '=' ends it.
std::map<std::string, tune::Parameters> TunerParameters(const std::vector<std::string>& items,
                                                        const std::vector<std::string>& tuners) {
  std::map<std::string, tune::Parameters> out;
  for (const std::string& item : items) {
    const size_t eq = item.find('=');
    const size_t colon = item.rfind(':', eq);
    if (eq == std::string::npos || colon == std::string::npos || colon == 0 || colon + 1 == eq)
      throw InvalidArgument("--param '" + item +
                            "': expected TUNER:key=value, e.g. pso:swarm_size=40");
    const std::string tuner = item.substr(0, colon);
    const std::string key = item.substr(colon + 1, eq - colon - 1);
    bool matched = false;
    for (const std::string& t : tuners)
      if (t == tuner || t.substr(0, t.find(':')) == tuner) {
        out[t].Set(key, item.substr(eq + 1));
        matched = true;
      }
    if (!matched)
      throw InvalidArgument("--param '" + item + "': no tuner '" + tuner + "' among --tuners");
  }
  return out;
}

void ListTuners(long budget) {
  std::cout << "Tuners (hyperparameters as a run of budget " << budget << " uses them):\n";
  for (const auto& info : tune::TunerRegistry()) {
    const std::string example = info.has_variants ? info.conformance.front().name : info.name;
    std::cout << "\n"
              << (info.has_variants ? info.name + ":ALGO" : info.name) << "  " << info.summary
              << "\n  budget: " << info.budget_rule << "\n";
    if (!info.concurrent_runs) std::cout << "  runs never overlap (process-wide state)\n";
    std::cout << "  " << (example == info.name ? "" : example + ": ");
    std::string line;
    for (const auto& [key, value] : tune::TunerParameterValues(example, {}, budget))
      line += (line.empty() ? "" : ", ") + key + "=" + value;
    std::cout << line << "\n";
  }
}

void RunBench(const BenchArgs& a, CLI::App* command) {
  if (a.list_tuners) return ListTuners(a.objective.budget);
  if (a.list_suites) return ListSuites();
  if (!a.suite.empty()) return RunSuite(a, command);
  if (a.out_dir.empty()) throw InvalidArgument("pzt bench: --out DIR is required");
  std::vector<IndexKind> indices;
  for (const auto& name : a.indices) indices.push_back(ParseIndexKind(name));
  size_t dimension = 0;
  SweepObjective(a, a.objective, a.observer_pole_range, a.target, command, indices, {}, a.out_dir,
                 &dimension);
}

void RunMerge(const MergeArgs& a) {
  sweep::SweepSettings settings;
  const std::vector<sweep::RunRecord> runs = sweep::MergeSweeps(a.dirs, a.out_dir, &settings);
  Finish(a.out_dir, runs, settings, a.no_plots);
}

}  // namespace

std::vector<sweep::RunRecord> SweepObjective(const BenchArgs& a, const ObjectiveArgs& args,
                                             const std::string& observer_pole_range,
                                             const TargetArgs& target, CLI::App* command,
                                             const std::vector<IndexKind>& indices,
                                             const sweep::BestKnown& best_known,
                                             const std::string& out_dir, size_t* dimension) {
  const LoopSpec<double> base = BuildLoopSpec(args.loop, command);
  const tune::PidObjectiveOptions objective = BuildObjective(args);
  const tune::Bounds bounds = BuildBounds(args);
  double pole_lo = 0.0, pole_hi = 0.0;
  if (!observer_pole_range.empty())
    std::tie(pole_lo, pole_hi) = ParseRange(observer_pole_range, "--tune-observer-poles");
  sweep::SweepOptions o;
  o.tuners = a.tuners;
  o.indices = indices;
  o.seeds = a.seeds;
  o.threads = args.threads;
  if (a.jobs < 0) ThrowViolation("--jobs", a.jobs, ">= 0 (0: the core count)");
  o.jobs =
      a.jobs > 0 ? a.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  o.parameters = TunerParameters(a.params, a.tuners);
  o.shard = sweep::Shard::Parse(a.shard);
  o.settings.budget_evaluations = args.budget;
  o.settings.base_seed = args.seed;
  o.settings.random_starts = !a.fixed_starts;
  if (target.active() && !observer_pole_range.empty())
    throw InvalidArgument(
        "--tune-observer-poles and --target do not combine (the target laws "
        "have their observer designed once)");
  o.settings.problem =
      ProblemJson(args, base, objective, bounds, observer_pole_range, target).dump();
  o.settings.best_known = best_known;
  o.progress = args.quiet ? nullptr : &std::cerr;
  const auto make_problem = [&](IndexKind index) -> std::unique_ptr<tune::Problem> {
    tune::PidObjectiveOptions with_index = objective;
    with_index.index = index;
    const auto for_plant = [&](const StageParams& plant) -> std::unique_ptr<tune::Problem> {
      LoopSpec<double> spec = base;
      spec.plant = plant;
      if (target.active()) return BuildTargetProblem(target, spec, with_index, bounds);
      if (observer_pole_range.empty())
        return std::make_unique<tune::PidProblem>(spec, with_index, bounds);
      return std::make_unique<tune::ObserverPidProblem>(spec, with_index, bounds, pole_lo, pole_hi);
    };
    if (auto robust = BuildRobustProblem(args, for_plant)) return robust;
    return for_plant(base.plant);
  };
  *dimension = make_problem(indices.at(0))->dimension();
  const sweep::SweepOutcome outcome = sweep::RunSweep(out_dir, o, make_problem);
  std::cout << "ran " << outcome.ran << " runs, skipped " << outcome.skipped << " already recorded";
  if (!outcome.damaged.empty())
    std::cout << "; dropped " << outcome.damaged.size()
              << " damaged rows of runs.csv (their runs were redone)";
  std::cout << "\n";
  Finish(out_dir, outcome.runs, outcome.settings, a.no_plots);
  WriteDesigns(out_dir, outcome.runs, best_known,
               [&](IndexKind index, const std::vector<double>& x) {
                 tune::PidObjectiveOptions with_index = objective;
                 with_index.index = index;
                 const PidGains gains{x.at(0), x.at(1), x.at(2)};
                 if (observer_pole_range.empty())
                   return tune::PidProblem(base, with_index, bounds).Analyse(gains);
                 return tune::ObserverPidProblem(base, with_index, bounds, pole_lo, pole_hi)
                     .At(x)
                     .Analyse(gains);
               });
  std::cout << "designs (index, overshoot, margins of every run's best point): " << out_dir
            << "/designs.csv\n";
  WarnConvergedFarFromBest(outcome.runs, best_known);
  BestGainsContext best{base, target, args.budget, [&](const sweep::RunRecord& r) {
                          if (observer_pole_range.empty()) return base.controller;
                          tune::PidObjectiveOptions with_index = objective;
                          with_index.index = r.key.index;
                          return tune::ObserverPidProblem(base, with_index, bounds, pole_lo,
                                                          pole_hi)
                              .At(r.gains)
                              .Spec(0, {r.gains[0], r.gains[1], r.gains[2]})
                              .controller;
                        }};
  std::cout << "the best run of each index as a gains file (simulate --gains, export --gains):";
  for (const std::string& file : WriteBestGains(out_dir, outcome.runs, best))
    std::cout << " " << out_dir << "/" << file;
  std::cout << "\n";
  return outcome.runs;
}

void AddBenchObjectiveOptions(CLI::App* c, ObjectiveArgs* objective,
                              std::string* observer_pole_range, TargetArgs* target) {
  AddObjectiveOptions(c, objective, false);
  // The tuners choose the gains, and early stops would make the budgets unequal, which is
  // what the comparison rests on.
  for (const char* name : {"--kp", "--ki", "--kd", "--gains", "--time-limit", "--patience"})
    c->remove_option(c->get_option(name));
  c->get_option("--budget")->description("Evaluations of the objective per run");
  c->get_option("--seed")->description("Base seed, mixed into the seed of every run");
  c->get_option("--quiet")->description("No progress lines on stderr");
  c->add_option("--tune-observer-poles", *observer_pole_range,
                "Tune the three observer poles too, each in LO:HI [rad/s] (e.g. -300:-1): a "
                "six-dimensional problem (Kp, Ki, Kd, p1, p2, p3); --observer-poles is then "
                "ignored")
      ->group("Objective");
  AddTargetOptions(c, target);
}

void RegisterBench(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  auto merge_args = std::make_shared<MergeArgs>();
  args->objective.budget = 400;
  CLI::App* c = app.add_subcommand("bench", CommandHelp("bench"));
  const std::vector<CLI::Option*> sweep_options = {
      c->add_option("--tuners", args->tuners, "Tuners, comma-separated: " + TunerList())
          ->delimiter(','),
      c->add_option("--indices", args->indices, "Indices, comma-separated: " + IndexNameList())
          ->delimiter(','),
      c->add_option("--seeds", args->seeds, "Runs per (tuner, index), seeds 1..N"),
      c->add_option("--jobs", args->jobs,
                    "Runs at once (0 = the core count); results do not depend on it"),
      c->add_option("--param", args->params,
                    "Hyperparameter of a tuner, TUNER:key=value (repeatable), e.g. "
                    "pso:swarm_size=40 or nlopt:xtol_rel=1e-6 (every nlopt tuner); the rest "
                    "are defaults, loop lengths sized to --budget (see --list-tuners)"),
      c->add_flag("--list-tuners", args->list_tuners,
                  "List the tuners, how each sizes itself to --budget, and their "
                  "hyperparameters, then exit"),
      c->add_option("--shard", args->shard, "Run slice K of N of the sweep (1-based), e.g. 3/8"),
      c->add_flag("--fixed-starts", args->fixed_starts,
                  "Local tuners start at the centre of the bounds in every run (as 'pzt tune')"),
      c->add_flag("--no-plots", args->no_plots, "Skip the PNG plots"),
      c->add_option("--out", args->out_dir,
                    "Output directory (created; resumed if it holds runs)")};
  c->add_option("--suite", args->suite,
                "Sweep every problem of a suite (a name from --list-suites, or a suite file) "
                "into --out/PROBLEM, then --out/suite.md; --budget, --seeds and --tuners "
                "override the suite's defaults (pagmo:cmaes and pagmo:xnes always join)")
      ->group("Suite");
  c->add_flag("--list-suites", args->list_suites, "List the suites and their problems, then exit")
      ->group("Suite");
  for (CLI::Option* option : sweep_options) option->capture_default_str()->group("Sweep");
  AddBenchObjectiveOptions(c, &args->objective, &args->observer_pole_range, &args->target);

  CLI::App* m = c->add_subcommand("merge", CommandHelp("bench merge"));
  m->add_option("dirs", merge_args->dirs, "Shard directories")
      ->required()
      ->check(CLI::ExistingDirectory);
  m->add_option("--out", merge_args->out_dir, "Output directory")->required();
  m->add_flag("--no-plots", merge_args->no_plots, "Skip the PNG plots");
  SetAction(c, [args, merge_args, c, m] {
    if (m->parsed())
      RunMerge(*merge_args);
    else
      RunBench(*args, c);
  });
}

}  // namespace pzt::cli

// pzt tune-thesis: the thesis' PSO flow for the five indices beside tables 5.3 / 5.4, and the
// tuners that beat the thesis' gains under the same scenario and bounds.

#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/thesis/thesis_flow.hpp"
#include "tune_options.hpp"

namespace pzt::cli {

namespace {

struct ThesisArgs {
  ObjectiveArgs objective;
  std::vector<std::string> tuners = thesis::DefaultComparisonTuners();
  std::string json_file;
};

nlohmann::json RunJson(const thesis::PsoRun& run) {
  nlohmann::json j = {{"Kp", run.result.x[0]},
                      {"Ki", run.result.x[1]},
                      {"Kd", run.result.x[2]},
                      {"cost", run.result.value},
                      {"evaluations", run.result.evaluations},
                      {"active", run.analysis.active}};
  j["step_metrics"] = run.have_info ? StepInfoToJson(run.info) : nlohmann::json();
  return j;
}

void PrintGains(const thesis::ThesisFlowResult& r) {
  std::printf("Gains and cost (%s over the scenario; table 5.3 beside the thesis PSO rerun)\n",
              "our index");
  std::printf("%-8s | %-32s %11s | %-32s %11s | %-32s %11s\n", "index", "thesis table 5.3", "cost",
              "thesis PSO, thesis init", "cost", "thesis PSO, uniform init", "cost");
  for (const auto& row : r.rows) {
    const auto& g = row.published.gains;
    const auto& a = row.thesis_init.result.x;
    const auto& b = row.uniform.result.x;
    std::printf(
        "%-8s | %9.4f %9.4f %9.5f    %11.5g | %9.4f %9.4f %9.5f    %11.5g | %9.4f %9.4f "
        "%9.5f    %11.5g\n",
        IndexName(row.published.index).c_str(), g.kp, g.ki, g.kd, row.thesis_cost, a[0], a[1], a[2],
        row.thesis_init.result.value, b[0], b[1], b[2], row.uniform.result.value);
  }
}

void PrintMetrics(const thesis::ThesisFlowResult& r) {
  std::printf(
      "\nStep metrics: thesis table 5.4 / our kernel with the thesis gains / thesis PSO "
      "(uniform init) gains\n");
  std::printf("%-8s | %-24s | %-24s | %-24s | %-24s\n", "index", "rise 0-90 % [ms]",
              "overshoot [%]", "settling 2 % [ms]", "ess [nm]");
  for (const auto& row : r.rows) {
    const auto& p = row.published;
    const StepInfo& t = row.thesis_info;
    const StepInfo& u = row.uniform.info;
    std::printf(
        "%-8s | %6.3g %8.3g %8.3g | %6.3g %8.3g %8.3g | %6.3g %8.3g %8.3g | %6.3g %8.3g "
        "%8.3g\n",
        IndexName(p.index).c_str(), p.rise_time_ms, t.rise_time_0_90_s * 1e3,
        u.rise_time_0_90_s * 1e3, p.overshoot_pct, t.overshoot_pct, u.overshoot_pct,
        p.settling_time_ms, t.settling_time_s * 1e3, u.settling_time_s * 1e3,
        p.steady_state_error_nm, t.steady_state_error * 1e9, u.steady_state_error * 1e9);
  }
}

void PrintComparison(const thesis::ThesisFlowResult& r, long budget) {
  std::printf(
      "\nTuners against the thesis gains (%ld evaluations each; local tuners start from "
      "the thesis gains)\n",
      budget);
  std::printf("%-8s %-20s %12s %12s %10s %8s %9s  %s\n", "index", "tuner", "thesis cost", "cost",
              "better %", "evals", "time [s]", "active constraints");
  for (const auto& e : r.comparison) {
    std::string active;
    for (const auto& s : e.active) active += (active.empty() ? "" : "; ") + s;
    std::printf("%-8s %-20s %12.6g %12.6g %+10.3f %8ld %9.3f  %s\n", IndexName(e.index).c_str(),
                e.tuner.c_str(), e.thesis_cost, e.result.value, e.improvement_pct(),
                e.result.evaluations, e.result.wall_time_s,
                active.empty() ? "none" : active.c_str());
  }
}

void Run(const ThesisArgs& a, CLI::App* command) {
  thesis::ThesisFlowOptions o;
  o.base = BuildLoopSpec(a.objective.loop, command);
  o.objective = BuildObjective(a.objective);
  o.bounds = BuildBounds(a.objective);
  o.seed = a.objective.seed;
  o.threads = a.objective.threads;
  o.comparison_tuners = a.tuners;
  o.comparison_budget = a.objective.budget;
  const auto owned = BuildCallbacks(a.objective);
  const std::vector<tune::Callback*> callbacks = Pointers(owned);
  const thesis::ThesisFlowResult r = thesis::RunThesisFlow(o, callbacks);
  PrintGains(r);
  PrintMetrics(r);
  PrintComparison(r, o.comparison_budget);
  if (!o.base.controller.Saturates())
    std::printf(
        "\nNo voltage limit (the thesis setting): every index falls as the gains grow "
        "(docs/model.md#no-voltage-limit), so tuners that beat the thesis gains do it on the upper "
        "bounds. Add --u-limit for a real amplifier.\n");
  if (a.json_file.empty()) return;
  nlohmann::json rows = nlohmann::json::array(), comparison = nlohmann::json::array();
  for (const auto& row : r.rows) {
    const auto& p = row.published;
    rows.push_back({{"index", IndexName(p.index)},
                    {"thesis",
                     {{"Kp", p.gains.kp},
                      {"Ki", p.gains.ki},
                      {"Kd", p.gains.kd},
                      {"cost", row.thesis_cost},
                      {"rise_time_ms", p.rise_time_ms},
                      {"overshoot_pct", p.overshoot_pct},
                      {"settling_time_ms", p.settling_time_ms},
                      {"steady_state_error_nm", p.steady_state_error_nm},
                      {"our_step_metrics", StepInfoToJson(row.thesis_info)}}},
                    {"pso_thesis_init", RunJson(row.thesis_init)},
                    {"pso_uniform_init", RunJson(row.uniform)}});
  }
  for (const auto& e : r.comparison)
    comparison.push_back({{"index", IndexName(e.index)},
                          {"tuner", e.tuner},
                          {"thesis_cost", e.thesis_cost},
                          {"cost", e.result.value},
                          {"Kp", e.result.x[0]},
                          {"Ki", e.result.x[1]},
                          {"Kd", e.result.x[2]},
                          {"improvement_pct", e.improvement_pct()},
                          {"evaluations", e.result.evaluations},
                          {"wall_time_s", e.result.wall_time_s},
                          {"termination", tune::TerminationName(e.result.termination)},
                          {"active", e.active}});
  WriteJsonFile(a.json_file, {{"rows", rows},
                              {"comparison", comparison},
                              {"seed", o.seed},
                              {"bounds", BoundsToJson(o.bounds)},
                              {"controller", ControllerToJson(o.base.controller)}});
}

}  // namespace

void RegisterTuneThesis(CLI::App& app) {
  auto args = std::make_shared<ThesisArgs>();
  CLI::App* c = app.add_subcommand("tune-thesis", CommandHelp("tune-thesis"));
  c->add_option("--tuners", args->tuners, "Tuners of the comparison")
      ->delimiter(',')
      ->capture_default_str();
  c->add_option("--json", args->json_file, "Also write the results to this JSON file");
  AddObjectiveOptions(c, &args->objective, false);
  for (const char* name : {"--robust", "--robust-stat", "--robust-seed", "--robust-check"})
    c->remove_option(c->get_option(name));
  SetAction(c, [args, c] { Run(*args, c); });
}

}  // namespace pzt::cli

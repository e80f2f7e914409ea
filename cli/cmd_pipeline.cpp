// pzt pipeline: the options of RunPipeline (pipeline.hpp), which does the work.

#include <iostream>

#include "commands.hpp"
#include "pipeline.hpp"

namespace pzt::cli {

void RegisterPipeline(CLI::App& app) {
  auto a = std::make_shared<PipelineOptions>();
  CLI::App* c = app.add_subcommand(
      "pipeline",
      "pzt's whole job on a stage log: identify the stage, tune its hybrid controller, export and\n"
      "verify the discrete controller, and write DIR/report.md with plots. Each step runs the\n"
      "pzt command a user would run (in this process), and the report lists those commands.\n"
      "Exit code 2 for a user error (before any step where it can be seen), 3 when a step's\n"
      "result is unusable (e.g. the tuned loop diverges).");
  c->add_option("logs", a->logs, "Stage log(s) of voltage and displacement")->required();
  c->add_option("--validate", a->validate, "Log(s) to validate the fit on");
  c->add_option("--time-col", a->time_col, "Time column (name or 1-based index)");
  c->add_option("--input-col", a->input_col, "Voltage column");
  c->add_option("--output-col", a->output_col, "Displacement column");
  c->add_option("--rate", a->rate_Hz, "Sample rate [Hz] of logs without a time column");
  c->add_option("--input-unit", a->input_unit, "Unit of the voltage column");
  c->add_option("--output-unit", a->output_unit, "Unit of the displacement column (m, um, ...)");
  c->add_option("--multistart", a->multistart, "Identification starts")->capture_default_str();
  c->add_option("--scenario", a->scenario,
                "Tuning and verification reference (default: a step to 80 % of the log's largest "
                "input)");
  c->add_option("--tuner", a->tuner, "Tuner (see pzt tune --help)")->capture_default_str();
  c->add_option("--index", a->index, "Index to minimise")->capture_default_str();
  c->add_option("--u-limit", a->u_limit, "Amplifier limits LO:HI [V] for tuning and export");
  c->add_option("--budget", a->budget, "Tuning evaluations")->capture_default_str();
  c->add_option("--seed", a->seed, "Tuning seed")->capture_default_str();
  c->add_option("--ts", a->ts_s, "Controller sample period [s]")->capture_default_str();
  c->add_option("--target", a->target,
                "Tune for the law this export target runs at --ts (pzt, ros2, linuxcnc, ...; "
                "see pzt tune --target) and verify that format first");
  c->add_option("--initial-state", a->initial_state,
                "The stage when the first command arrives, in tune --target and the "
                "verification: rest (at rest at 0 V) or first-command (h = 0 there, as the "
                "continuous design)")
      ->capture_default_str()
      ->check(CLI::IsMember({"rest", "first-command"}));
  c->add_option("--formats", a->formats, "Export formats, comma-separated")->capture_default_str();
  c->add_option("--out", a->out_dir, "Output directory")->required();
  SetAction(c, [a] {
    const PipelineResult r = RunPipeline(*a);
    std::cout << "pzt pipeline: report in " << r.report_file << "\n";
  });
}

}  // namespace pzt::cli

// pzt pipeline: the options of RunPipeline (pipeline.hpp), which does the work, and its recipe
// file (recipe.yaml beside the report: the options as given, to rerun with --recipe).

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "pipeline.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/export/targets.hpp"

namespace pzt::cli {

namespace {

// The options given on the command line, in order, as (flag, value); flags as "--x" with
// value "" for a flag; the logs as ("logs", file).
std::vector<std::pair<std::string, std::string>> GivenOptions(CLI::App* c) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const CLI::Option* o : c->get_options()) {
    if (o->count() == 0 || o->get_name() == "--out" || o->get_name() == "--help" ||
        o->get_name() == "--recipe")
      continue;
    const std::string name = o->get_name().empty() ? "logs" : o->get_name();
    if (o->get_expected_min() == 0) {  // a flag
      out.emplace_back(name, "");
      continue;
    }
    // Files as absolute paths, so that the recipe reruns from anywhere.
    const bool file = name == "logs" || name == "--validate";
    for (const std::string& v : o->results())
      out.emplace_back(name, file ? std::filesystem::absolute(v).string() : v);
  }
  return out;
}

// The command line a recipe stands for: pipeline LOGS... --flag value ... --out DIR.
std::vector<std::string> RecipeCommand(const std::string& file, const std::string& out) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw InputError(file, e.mark.line + 1, "", std::string("not a recipe: ") + e.what());
  }
  if (!root["pipeline"] || !root["pipeline"].IsSequence())
    throw InputError(file, 1, "pipeline", "a recipe is a map with the list 'pipeline'");
  std::vector<std::string> args = {"pipeline"}, options;
  for (const YAML::Node& item : root["pipeline"]) {
    if (!item.IsMap() || item.size() != 1)
      throw InputError(file, item.Mark().line + 1, "pipeline", "each entry is one 'flag: value'");
    const std::string flag = item.begin()->first.as<std::string>();
    const std::string value = item.begin()->second.as<std::string>();
    if (flag == "logs") {
      args.push_back(value);
    } else if (flag.rfind("--", 0) == 0) {
      options.push_back(flag);
      if (!value.empty()) options.push_back(value);
    } else {
      throw InputError(file, item.Mark().line + 1, flag, "a flag starts with --");
    }
  }
  args.insert(args.end(), options.begin(), options.end());
  args.insert(args.end(), {"--out", out});
  return args;
}

}  // namespace

void RegisterPipeline(CLI::App& app) {
  auto a = std::make_shared<PipelineOptions>();
  auto recipe = std::make_shared<std::string>();
  auto ambiguous = std::make_shared<std::string>();
  CLI::App* c = app.add_subcommand(
      "pipeline",
      "pzt's whole job on a stage log: identify the stage, tune its hybrid controller for the\n"
      "law it will run (the target's discrete law at --ts, zero-order hold, under the fit's\n"
      "sensor noise), check the deployed loop, export and verify the controller, and write\n"
      "DIR/report.md with plots and DIR/recipe.yaml (rerun it with --recipe). Each step runs\n"
      "the pzt command a user would run (in this process); the report lists those commands.\n"
      "Gates (docs/export.md#pzt-pipeline) refuse a result that must not be deployed: exit 3, no\n"
      "controller file, and report.md says why. Exit 2 for a user error.");
  c->add_option("logs", a->logs, "Stage log(s) of voltage and displacement");
  c->add_option("--recipe", *recipe,
                "Rerun a recipe.yaml of an earlier run exactly (only --out may be given beside)");
  const char* read = "Reading the logs (as pzt identify)";
  c->add_option("--validate", a->validate, "Log(s) to validate the fit on")->group(read);
  c->add_option("--time-col", a->time_col, "Time column (name or 1-based index)")->group(read);
  c->add_option("--input-col", a->input_col, "Voltage column")->group(read);
  c->add_option("--output-col", a->output_col, "Displacement column")->group(read);
  c->add_option("--rate", a->rate_Hz, "Sample rate [Hz] of logs without a time column")
      ->group(read);
  c->add_option("--time-unit", a->time_unit, "Unit of the time column (s, ms, us)")->group(read);
  c->add_option("--input-unit", a->input_unit, "Unit of the voltage column")->group(read);
  c->add_option("--output-unit", a->output_unit, "Unit of the displacement column (m, um, ...)")
      ->group(read);
  const char* fit = "Identification (pzt identify's options)";
  c->add_option("--multistart", a->multistart,
                "Extra identification starts (0: identify's default, which searches globally "
                "only when the default start's fit needs it)")
      ->capture_default_str()
      ->group(fit);
  c->add_option("--free", a->free, "identify --free (repeatable)")->group(fit);
  c->add_option("--fix", a->fix, "identify --fix name=value (repeatable)")->group(fit);
  c->add_option("--fit-bounds", a->fit_bounds, "identify --bounds name=lo:hi (repeatable)")
      ->group(fit);
  c->add_option("--fit-initial-state", a->fit_initial_state,
                "identify --initial-state: the stage's state at the start of the log")
      ->group(fit);
  const char* tune = "Tuning (pzt tune's options)";
  c->add_option("--scenario", a->scenario,
                "Tuning and verification reference (default: a step to 80 % of the log's largest "
                "input)")
      ->group(tune);
  c->add_option("--tuner", a->tuner, "Tuner (see pzt tune --help)")
      ->capture_default_str()
      ->group(tune);
  c->add_option("--index", a->index, "Index to minimise")->capture_default_str()->group(tune);
  c->add_option("--u-limit", a->u_limit, "Amplifier limits LO:HI [V] for tuning and export")
      ->group(tune);
  c->add_option("--bounds", a->gain_bounds,
                "Gain bounds KP_LO:KP_HI,KI_LO:KI_HI,KD_LO:KD_HI (tune --bounds); gains that end "
                "on an upper bound are retuned once with it widened 4x")
      ->group(tune);
  c->add_option("--budget", a->budget, "Tuning evaluations")->capture_default_str()->group(tune);
  c->add_option("--seed", a->seed, "Tuning seed")->capture_default_str()->group(tune);
  c->add_option("--robust", a->robust, "Tune over N plants drawn from the fit's uncertainty")
      ->group(tune);
  c->add_option("--max-overshoot", a->max_overshoot_pct, "Maximum overshoot [%]")->group(tune);
  c->add_option("--min-phase-margin", a->min_phase_margin_deg,
                "Phase margin of the deployed loop at least this [deg]; a tuning constraint and "
                "a gate")
      ->capture_default_str()
      ->group(tune);
  c->add_option("--max-sensitivity", a->max_sensitivity,
                "Peak sensitivity Ms of the deployed loop at most this; a tuning constraint and "
                "a gate")
      ->capture_default_str()
      ->group(tune);
  c->add_option("--max-crossover", a->max_crossover_rad_per_s,
                "Gain crossover of the deployed loop at most this [rad/s]; 0: half the "
                "identification log's Nyquist frequency (what the log can show)")
      ->capture_default_str()
      ->group(tune);
  c->add_option("--loop-initial-state", a->loop_initial_state,
                "The stage when the first command arrives, in tuning and verification (tune "
                "--initial-state): rest (at rest at 0 V) or first-command (h = 0 there)")
      ->capture_default_str()
      ->check(CLI::IsMember({"rest", "first-command"}))
      ->group(tune);
  c->add_option("--initial-state", *ambiguous,
                "Refused: say --fit-initial-state (identify's) or "
                "--loop-initial-state (tune's)")
      ->group(tune);
  const char* law = "The deployed law";
  c->add_option("--ts", a->ts_s, "Controller sample period [s]")->capture_default_str()->group(law);
  c->add_option("--target", a->target,
                "Whose law is tuned and verified first: " + TargetNamesByLaw())
      ->capture_default_str()
      ->group(law);
  c->add_flag("--computation-delay", a->computation_delay,
              "The command of a sample is applied one sample later")
      ->group(law);
  c->add_option("--tf", a->tf_s,
                "Derivative filter Tf [s]; 0: chosen from the sensor noise (the derivative adds "
                "at most a quarter of --max-ringing, as an RMS, to the command)")
      ->capture_default_str()
      ->group(law);
  c->add_option("--sensor-noise", a->sensor_noise_m,
                "RMS sensor noise [m] in tuning and the checks (default: the fit's noise "
                "estimate)")
      ->group(law);
  c->add_option("--ros-distro", a->ros_distro,
                "ros2 file: " + JoinNames(kRosDistroNames, ", ", " or "))
      ->capture_default_str()
      ->group(law);
  c->add_option("--unit", a->unit,
                "The controller's displacement unit: " + JoinNames(kLengthUnitNames, ", ", " or "))
      ->capture_default_str()
      ->group(law);
  c->add_option("--dof", a->dof, "Joint name in the ros2 file")->capture_default_str()->group(law);
  c->add_option("--formats", a->formats, "Export formats, comma-separated")
      ->capture_default_str()
      ->group(law);
  const char* gates = "Gates";
  c->add_option("--max-ringing", a->max_ringing_pct,
                "Peak to peak of the command after arrival under the sensor noise, at most this "
                "% of the drive range (--u-limit, else the log's voltage range)")
      ->capture_default_str()
      ->group(gates);
  c->add_option("--max-degradation", a->max_degradation_pct,
                "The verified file's law at most this % worse than the law tuned")
      ->capture_default_str()
      ->group(gates);
  c->add_option("--out", a->out_dir, "Output directory")->required();
  SetAction(c, [a, c, recipe, ambiguous] {
    if (!ambiguous->empty())
      throw InvalidArgument(
          "--initial-state is ambiguous in the pipeline: --fit-initial-state is identify's (the "
          "stage at the start of the log), --loop-initial-state is tune's (the stage when the "
          "first command arrives)");
    if (!recipe->empty()) {
      for (const auto& [flag, value] : GivenOptions(c))
        throw InvalidArgument("--recipe reruns a recipe exactly: " + flag +
                              " cannot be given beside it (only --out)");
      RunCommandLine(RecipeCommand(*recipe, a->out_dir));
      return;
    }
    if (a->logs.empty()) throw InvalidArgument("give the stage log(s) to work on, or --recipe");
    const PipelineResult r = RunPipeline(*a, GivenOptions(c));
    std::cout << "pzt pipeline: report in " << r.report_file << "\n";
  });
}

}  // namespace pzt::cli

// pzt pipeline: the options of RunPipeline (pipeline.hpp), which does the work, and its recipe
// file (recipe.yaml beside the report: the options as given, to rerun with --recipe).

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "log_read_options.hpp"
#include "option_group.hpp"
#include "pipeline.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/export/targets.hpp"
#include "step_options.hpp"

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
    const bool file =
        name == "logs" || name == "--validate" || name == "--validate-periodic" || name == "--spec";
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
  CLI::App* c = app.add_subcommand("pipeline", CommandHelp("pipeline"));
  c->add_option("logs", a->logs, "Stage log(s) of voltage and displacement");
  c->add_option("--recipe", *recipe,
                "Rerun a recipe.yaml of an earlier run exactly (only --out may be given beside)");
  const OptionGroup read(c, "Reading the logs (as pzt identify)");
  read.Plain("--validate", a->validate, "Log(s) to validate the fit on");
  AddLogReadOptions(c, &a->log, read.name());
  // identify's flags that tune has too take "fit-".
  auto identify = std::make_shared<StepOptions>(
      c, StepOptions::Spec{RegisterIdentify,
                           "identify",
                           "Identification (pzt identify's options)",
                           {"--out", "--report", "--sensor-noise"},
                           {{"--model", "--fit-model"},
                            {"--bounds", "--fit-bounds"},
                            {"--initial-state", "--fit-initial-state"},
                            {"--seed", "--fit-seed"},
                            {"--threads", "--fit-threads"}}});
  const OptionGroup tuning(c, "Tuning (pzt tune's options)");
  tuning.Plain("--scenario", a->scenario,
               "Tuning and verification reference (default: a step to 80 % of the log's largest "
               "input)");
  tuning.Add("--tuner", a->tuner, "Tuner (see pzt tune --help)");
  tuning.Add("--index", a->index, "Index to minimise");
  tuning.Plain("--u-limit", a->u_limit,
               "Amplifier limits LO:HI [V] for tuning and export (default: the logs' voltage "
               "range, the drive the logs show the amplifier giving)");
  tuning.Plain("--bounds", a->gain_bounds,
               "Gain bounds KP_LO:KP_HI,KI_LO:KI_HI,KD_LO:KD_HI (tune --bounds); gains that end "
               "on an upper bound are retuned once with it widened 4x");
  tuning.Add("--budget", a->budget, "Tuning evaluations");
  tuning.Add("--seed", a->seed, "Tuning seed");
  tuning.Plain("--robust", a->robust, "Tune over N plants drawn from the fit's uncertainty");
  tuning.Plain("--max-overshoot", a->max_overshoot_pct, "Maximum overshoot [%]");
  tuning.Add("--min-phase-margin", a->min_phase_margin_deg,
             "Phase margin of the deployed loop at least this [deg]; a tuning constraint and "
             "a gate");
  tuning.Add("--max-sensitivity", a->max_sensitivity,
             "Peak sensitivity Ms of the deployed loop at most this; a tuning constraint and "
             "a gate");
  tuning.Add("--max-crossover", a->max_crossover_rad_per_s,
             "Gain crossover of the deployed loop at most this [rad/s]; 0: half the "
             "identification log's Nyquist frequency (what the log can show)");
  c->add_option("--loop-initial-state", a->loop_initial_state,
                "The stage when the first command arrives, in tuning and verification (tune "
                "--initial-state): rest (at rest at 0 V) or first-command (h = 0 there)")
      ->capture_default_str()
      ->check(CLI::IsMember({"rest", "first-command"}))
      ->group(tuning.name());
  tuning.Plain("--initial-state", *ambiguous,
               "Refused: say --fit-initial-state (identify's) or "
               "--loop-initial-state (tune's)");
  const OptionGroup law(c, "The deployed law");
  law.Add("--ts", a->ts_s, "Controller sample period [s]");
  law.Add("--target", a->target, "Whose law is tuned and verified first: " + TargetNamesByLaw());
  law.Flag("--computation-delay", a->computation_delay,
           "The command of a sample is applied one sample later");
  law.Add("--tf", a->tf_s,
          "Derivative filter Tf [s]; 0: chosen from the sensor noise (the derivative adds "
          "at most a quarter of --max-ringing, as an RMS, to the command)");
  law.Plain("--sensor-noise", a->sensor_noise_m,
            "RMS sensor noise [m] in tuning and the checks, as white noise (default: the RMS "
            "of the fit's noise model over the whole band; the top of the band's estimate "
            "where identify's misfit test says the residual holds model error); identify "
            "checks the fit's residual against it (identify --sensor-noise)");
  law.Add("--ros-distro", a->ros_distro, "ros2 file: " + JoinNames(kRosDistroNames, ", ", " or "));
  law.Add("--unit", a->unit,
          "The controller's displacement unit: " + JoinNames(kLengthUnitNames, ", ", " or "));
  law.Add("--dof", a->dof, "Joint name in the ros2 file");
  law.Add("--formats", a->formats, "Export formats, comma-separated");
  const OptionGroup gates(c, "Gates");
  gates.Add("--max-ringing", a->max_ringing_pct,
            "Peak to peak of the command after arrival under the sensor noise, at most this "
            "% of the drive range (--u-limit, else the log's voltage range)");
  gates.Add("--max-degradation", a->max_degradation_pct,
            "The verified file's law at most this % worse than the law tuned");
  // Every other option of tune's, but those the pipeline sets from the fit and the gates.
  auto tune = std::make_shared<StepOptions>(
      c, StepOptions::Spec{RegisterTune,
                           "tune",
                           "Tuning (pzt tune's options)",
                           {"--out", "--plant", "--quiet", "--mode", "--gains",
                            "--derivative-noise", "--max-ringing-pp"},
                           {}});
  c->add_option("--out", a->out_dir, "Output directory")->required();
  SetAction(c, [a, c, recipe, ambiguous, identify, tune] {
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
    a->identify_arguments = identify->Arguments();
    a->tune_arguments = tune->Arguments();
    const PipelineResult r = RunPipeline(*a, GivenOptions(c));
    std::cout << "pzt pipeline: report in " << r.report_file << "\n";
  });
}

}  // namespace pzt::cli

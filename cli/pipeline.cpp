#include "pipeline.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "loop_options.hpp"
#include "pipeline_gates.hpp"
#include "pipeline_plots.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/core/indices.hpp"
#include "pzt/core/sampled_data.hpp"
#include "pzt/core/signals.hpp"
#include "pzt/export/controller_export.hpp"
#include "pzt/export/targets.hpp"
#include "pzt/identify/stage_log.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/signal_spec.hpp"
#include "pzt/io/table.hpp"
#include "pzt/tune/gains_file.hpp"
#include "pzt/tune/tuner.hpp"

namespace pzt::cli {

namespace {

namespace fs = std::filesystem;

std::string Number(double v, const char* format = "%.17g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::vector<std::string> SplitFormats(const std::string& formats) {
  std::vector<std::string> out;
  std::stringstream in(formats);
  for (std::string f; std::getline(in, f, ',');) out.push_back(f);
  return out;
}

// Runs one step in this process and records it. Its stdout (the JSON a user would read) is
// dropped: the files it writes are the pipeline's record. Errors name the step.
void RunStep(const std::string& title, const std::vector<std::string>& args,
             PipelineResult* result) {
  const std::string command = CommandLineText(args);
  result->steps.push_back({title, command});
  std::cerr << "pzt pipeline: " << title << ": " << command << "\n";
  std::ostringstream dropped;
  const std::string where = "pipeline step '" + title + "' (" + command + "): ";
  try {
    RunCommandLine(args, &dropped);
  } catch (const UnusableResult& e) {
    throw UnusableResult(where + e.what());
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(where + e.what());
  } catch (const InputError& e) {
    throw InvalidArgument(where + e.what());
  }
}

// Unless given, a step to 80 % of the largest voltage the first log applies, so that tuning
// stays in the range the fit has seen.
std::string DefaultScenario(const PipelineOptions& a) {
  const identify::StageLog log = identify::ReadStageLog(a.logs.front(), LogReadOptionsOf(a));
  double u_max = 0.0;
  for (double u : log.u_V) u_max = std::max(u_max, std::abs(u));
  char buf[64];
  std::snprintf(buf, sizeof buf, "step:amplitude=%.2g", 0.8 * u_max);
  return buf;
}

// The export formats in order; the first is verified: the target's format.
std::vector<std::string> ExportOrder(const PipelineOptions& a) {
  std::vector<std::string> formats = SplitFormats(a.formats);
  const std::string verified = a.target == "pzt" ? "" : a.target;
  if (verified.empty()) return formats;
  const auto it = std::find(formats.begin(), formats.end(), verified);
  if (it == formats.end())
    formats.insert(formats.begin(), verified);
  else
    std::rotate(formats.begin(), it, it + 1);
  return formats;
}

void Add(std::vector<std::string>* args, const char* flag, const std::string& value) {
  if (!value.empty()) args->insert(args->end(), {flag, value});
}

std::vector<std::string> IdentifyCommand(const PipelineOptions& a, const std::string& fit,
                                         const std::string& report_dir) {
  std::vector<std::string> c = {"identify"};
  c.insert(c.end(), a.logs.begin(), a.logs.end());
  const std::vector<std::string> read = LogReadArguments(a.log);
  c.insert(c.end(), read.begin(), read.end());
  for (const auto& v : a.validate) Add(&c, "--validate", v);
  c.insert(c.end(), a.identify_arguments.begin(), a.identify_arguments.end());
  if (a.sensor_noise_m > 0) Add(&c, "--sensor-noise", Number(a.sensor_noise_m));
  c.insert(c.end(), {"--out", fit, "--report", report_dir});
  return c;
}

// The gains against an upper bound (within 1 % of the range): their names.
std::vector<int> AtUpperBounds(const GainsFile& g, tune::Bounds* bounds) {
  const nlohmann::json& t = g.tuning;
  std::vector<int> out;
  if (!t.contains("constraints") || !t["constraints"].contains("bounds")) return out;
  const nlohmann::json& b = t["constraints"]["bounds"];
  const char* names[] = {"Kp", "Ki", "Kd"};
  const double v[] = {g.gains.kp, g.gains.ki, g.gains.kd};
  bounds->lower.assign(3, 0.0);
  bounds->upper.assign(3, 0.0);
  for (int i = 0; i < 3; ++i) {
    bounds->lower[i] = b[names[i]][0].get<double>();
    bounds->upper[i] = b[names[i]][1].get<double>();
    if (v[i] >= bounds->upper[i] - 0.01 * (bounds->upper[i] - bounds->lower[i])) out.push_back(i);
  }
  return out;
}

std::string BoundsText(const tune::Bounds& b) {
  std::string s;
  for (int i = 0; i < 3; ++i)
    s += (i ? "," : "") + Number(b.lower[i], "%.10g") + ":" + Number(b.upper[i], "%.10g");
  return s;
}

void WriteRecipe(const std::string& file,
                 const std::vector<std::pair<std::string, std::string>>& recipe) {
  YAML::Emitter y;
  y << YAML::Comment("pzt pipeline recipe: rerun with `pzt pipeline --recipe " +
                     fs::path(file).filename().string() + " --out NEW_DIR`");
  y << YAML::BeginMap << YAML::Key << "pipeline" << YAML::Value << YAML::BeginSeq;
  for (const auto& [flag, value] : recipe)
    y << YAML::BeginMap << YAML::Key << flag << YAML::Value << YAML::DoubleQuoted << value
      << YAML::EndMap;
  y << YAML::EndSeq << YAML::EndMap;
  WriteFileAtomically(file, std::string(y.c_str()) + "\n");
}

}  // namespace

void PipelineOptions::Validate() const {
  if (logs.empty()) throw InvalidArgument("give the stage log to work on");
  if (out_dir.empty()) throw InvalidArgument("--out DIR is required");
  if (formats.empty()) throw InvalidArgument("--formats is empty; e.g. json,c-header");
  for (const std::string& format : SplitFormats(formats)) FindExportFormat(format);
  tune::CreateTuner(tuner);
  ParseIndexKind(index);
  if (!u_limit.empty()) ParseRange(u_limit, "--u-limit");
  if (!scenario.empty()) ParseSignalSpec(scenario);
  if (!gain_bounds.empty()) tune::ParseGainBounds(gain_bounds);
  if (!(ts_s > 0)) ThrowViolation("--ts", ts_s, "> 0");
  CheckTargetName(target);
  ParseRosDistro(ros_distro);
  ParseLengthUnit(unit);
  ParseSampledStart(loop_initial_state);
  if (budget <= 0) ThrowViolation("--budget", budget, "> 0");
  if (robust < 0) ThrowViolation("--robust", robust, ">= 0");
  if (tf_s < 0) ThrowViolation("--tf", tf_s, ">= 0");
  if (!(max_ringing_pct > 0)) ThrowViolation("--max-ringing", max_ringing_pct, "> 0 %");
  if (!(max_degradation_pct > 0)) ThrowViolation("--max-degradation", max_degradation_pct, "> 0 %");
  if (!(min_phase_margin_deg > 0 && min_phase_margin_deg < 180))
    ThrowViolation("--min-phase-margin", min_phase_margin_deg, "in (0, 180) deg");
  if (!(max_sensitivity > 1)) ThrowViolation("--max-sensitivity", max_sensitivity, "> 1");
  if (max_crossover_rad_per_s < 0)
    ThrowViolation("--max-crossover", max_crossover_rad_per_s, ">= 0 (0: from the log)");
}

PipelineResult RunPipeline(const PipelineOptions& a,
                           const std::vector<std::pair<std::string, std::string>>& recipe) {
  a.Validate();
  CreateOutputDirectory(a.out_dir, "--out");
  const std::string d = a.out_dir;
  const std::string fit_file = d + "/fit.json";
  std::string gains = d + "/gains.json";
  const std::string scenario = a.scenario.empty() ? DefaultScenario(a) : a.scenario;
  PipelineResult result;
  result.report_file = d + "/report.md";
  WriteRecipe(d + "/recipe.yaml", recipe);
  // Every ending writes the report; a refusal then exits 3.
  const auto finish = [&]() -> PipelineResult {
    WriteFileAtomically(result.report_file, PipelineReport(a, result));
    if (!result.refused) return result;
    std::string why;
    for (const GateVerdict& v : result.verdicts)
      if (v.kind == GateVerdict::Kind::kRefuse) why += (why.empty() ? "" : "; ") + v.name;
    throw UnusableResult("refused (" + why + "): no controller written; " + result.report_file +
                         " says why");
  };

  RunStep("identify the stage from its log", IdentifyCommand(a, fit_file, d + "/identify"),
          &result);
  const nlohmann::json fit = ReadJsonFile(fit_file);
  const nlohmann::json& diagnostics = fit.value("diagnostics", nlohmann::json::object());
  for (const auto& w : diagnostics.value("warnings", nlohmann::json::array()))
    result.fit_warnings.push_back(w.get<std::string>());
  result.verdicts = FitGates(a, fit);
  if ((result.refused = Refuses(result.verdicts))) return finish();

  const DataSupport data = MeasureDataSupport(a);
  const FitNoise fit_noise = FitNoiseOf(fit);
  const double noise_m = a.sensor_noise_m >= 0 ? a.sensor_noise_m : fit_noise.rms_m;
  if (a.sensor_noise_m < 0 && noise_m > 0)
    result.notes.push_back("Sensor noise in tuning and the checks: " + fit_noise.description +
                           " (--sensor-noise replaces it).");
  // The amplifier's limits: --u-limit, else the range the logs show it delivering, so that the
  // design never counts on a voltage no log has shown the amplifier give.
  std::string u_limit = a.u_limit;
  if (u_limit.empty() && data.input_max_V > data.input_min_V) {
    u_limit = Number(data.input_min_V) + ":" + Number(data.input_max_V);
    result.notes.push_back("No --u-limit: the command is limited to the logs' voltage range, " +
                           Number(data.input_min_V, "%.4g") + " .. " +
                           Number(data.input_max_V, "%.4g") +
                           " V (give the amplifier's own limits with --u-limit LO:HI).");
  }
  double drive_range_V = data.input_range_V;
  if (!u_limit.empty()) {
    const auto [lo, hi] = ParseRange(u_limit, "--u-limit");
    if (std::isfinite(hi - lo)) drive_range_V = hi - lo;
  }
  const double max_crossover =
      a.max_crossover_rad_per_s > 0 ? a.max_crossover_rad_per_s : 0.5 * data.nyquist_rad_per_s;
  const double ringing_limit_V = a.max_ringing_pct / 100.0 * drive_range_V;

  const auto tune_command = [&](const std::string& bounds, const std::string& out) {
    std::vector<std::string> t = {"tune",  "--tuner", a.tuner, "--index",
                                  a.index, "--plant", fit_file};
    Add(&t, "--u-limit", u_limit);
    t.insert(t.end(), {"--target", a.target, "--ts", Number(a.ts_s), "--initial-state",
                       a.loop_initial_state});
    if (a.computation_delay) t.push_back("--computation-delay");
    if (a.target == "ros2") Add(&t, "--ros-distro", a.ros_distro);
    if (a.tf_s > 0) Add(&t, "--tf", Number(a.tf_s));
    if (noise_m > 0) {
      Add(&t, "--sensor-noise", Number(noise_m));
      // A quarter of the chatter allowed, as an RMS (p-p ~ 6 RMS for Gaussian noise).
      if (a.tf_s == 0 && a.target == "pzt")
        Add(&t, "--derivative-noise", Number(ringing_limit_V / 24.0));
    }
    // Tuned to 80 % of the gate's limit: the gate checks another noise sequence.
    Add(&t, "--max-ringing-pp", Number(0.8 * ringing_limit_V));
    Add(&t, "--max-crossover", Number(max_crossover));
    Add(&t, "--min-phase-margin", Number(a.min_phase_margin_deg));
    Add(&t, "--max-sensitivity", Number(a.max_sensitivity));
    if (std::isfinite(a.max_overshoot_pct)) Add(&t, "--max-overshoot", Number(a.max_overshoot_pct));
    Add(&t, "--bounds", bounds);
    if (a.robust > 0) Add(&t, "--robust", std::to_string(a.robust));
    t.insert(t.end(), a.tune_arguments.begin(), a.tune_arguments.end());
    t.insert(t.end(), {"--scenario", scenario, "--budget", std::to_string(a.budget), "--seed",
                       std::to_string(a.seed), "--quiet", "--out", out});
    return t;
  };
  const std::string title = "tune the hybrid controller for the " + a.target + " law at Ts";
  try {
    RunStep(title, tune_command(a.gain_bounds, gains), &result);
    // Gains on their upper bounds: the bound's answer, not the loop's. Widen those once.
    tune::Bounds bounds;
    const GainsFile first = ReadGainsFile(gains);
    const std::vector<int> at_bounds = AtUpperBounds(first, &bounds);
    if (!at_bounds.empty()) {
      const tune::Bounds old = bounds;
      for (int i : at_bounds) bounds.upper[i] *= 4.0;
      const std::string widened = d + "/gains_widened.json";
      RunStep("tune again with the bounds the gains pressed against widened 4x",
              tune_command(BoundsText(bounds), widened), &result);
      const GainsFile second = ReadGainsFile(widened);
      const double c1 = first.tuning.value("cost", 0.0), c2 = second.tuning.value("cost", 0.0);
      const bool moved = c2 < c1 * (1 - 1e-3);
      result.notes.push_back(
          std::string("Gains at their upper bounds (") + BoundsText(old) +
          "): retuned with the bounds widened 4x (" + BoundsText(bounds) + "); the optimum " +
          (moved ? "moved (cost " + Number(c1, "%.6g") + " -> " + Number(c2, "%.6g") +
                       "): the widened run is used"
                 : "did not move (cost " + Number(c1, "%.6g") + " -> " + Number(c2, "%.6g") +
                       "): the constraints, not the bounds, hold it; the first run is used"));
      if (moved) gains = widened;
    }
  } catch (const UnusableResult& e) {
    result.verdicts.push_back({"tuning", e.what(), "gains that neither diverge nor go unstable",
                               GateVerdict::Kind::kRefuse,
                               "no gains found that keep the deployed loop stable"});
    result.refused = true;
    return finish();
  }
  result.gains_file = gains;
  const GainsFile tuned = ReadGainsFile(gains);
  const nlohmann::json target_run = tuned.tuning.value("target_run", nlohmann::json::object());
  const double tf_tuned = target_run.value("derivative_filter_s", 0.0);
  const double tf = tf_tuned > 0 ? tf_tuned : a.ts_s;

  const DeployedLoop loop = AnalyseDeployed(a, gains, scenario, noise_m, tf, drive_range_V);
  for (GateVerdict& v : LoopGates(a, loop, data, max_crossover)) result.verdicts.push_back(v);

  const double window_s = PlotWindow(loop);
  RunStep("replay the tuned loop (continuous design, the deployed Tf)",
          {"simulate", "--plant", fit_file, "--gains", gains, "--derivative-filter", Number(tf),
           "--signal", scenario, "--t-end", Number(window_s), "--out", d + "/step_response.csv",
           "--json", d + "/simulate.json"},
          &result);
  WriteLoopPlots(d, loop, scenario, window_s);
  result.deployed = DeployedJson(loop, window_s);
  WriteFileAtomically(d + "/deployed.json", result.deployed.dump(2) + "\n");
  if ((result.refused = Refuses(result.verdicts))) return finish();

  bool first = true;
  const bool inverse_feedforward = fit.value("model", "") == "pi";
  for (const std::string& format : ExportOrder(a)) {
    if (inverse_feedforward && !FindExportFormat(format).carries_inverse_operator) {
      result.verdicts.push_back(
          {"export as " + format, "not written", "a law with the feedforward",
           GateVerdict::Kind::kWarn,
           "the Prandtl-Ishlinskii fit's hybrid controller feeds forward its inverse operator, "
           "which the " +
               format +
               " law has no place for (docs/export.md); json, yaml and "
               "c-header carry it"});
      continue;
    }
    // The file name each consumer expects (.m, .ini, .ros2.yaml, ...): the format registry's.
    const std::string file = "controller." + FindExportFormat(format).extension;
    // The verified file is written aside, and kept only if its verification passes.
    const std::string out = first ? d + "/.unverified." + file : d + "/" + file;
    std::vector<std::string> args = {"export",   "--gains", gains,  "--plant",      fit_file,
                                     "--format", format,    "--ts", Number(a.ts_s), "--tf",
                                     Number(tf), "--unit",  a.unit};
    if (format == "ros2") args.insert(args.end(), {"--ros-distro", a.ros_distro, "--dof", a.dof});
    if (a.computation_delay) args.push_back("--computation-delay");
    if (first)
      args.insert(args.end(), {"--verify", "--scenario", scenario, "--initial-state",
                               a.loop_initial_state, "--verification", d + "/verification.json"});
    args.insert(args.end(), {"--force", "--out", out});
    try {
      RunStep(first ? "export, and verify the discrete controller" : "export as " + format, args,
              &result);
    } catch (const UnusableResult& e) {
      fs::remove(out);
      result.verdicts.push_back({"verification", e.what(), "stable, not degraded",
                                 GateVerdict::Kind::kRefuse, "the exported law fails"});
      result.refused = true;
      return finish();
    }
    if (first) {
      const GateVerdict v = VerificationGate(a, ReadJsonFile(d + "/verification.json"), target_run);
      result.verdicts.push_back(v);
      if (v.kind == GateVerdict::Kind::kRefuse) {
        fs::remove(out);
        result.refused = true;
        return finish();
      }
      fs::rename(out, d + "/" + file);
    }
    result.exported.push_back(file + " (" + format + ")");
    first = false;
  }
  return finish();
}

}  // namespace pzt::cli

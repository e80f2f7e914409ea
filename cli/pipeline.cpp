#include "pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "loop_options.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/core/indices.hpp"
#include "pzt/core/sampled_data.hpp"
#include "pzt/core/signals.hpp"
#include "pzt/core/table.hpp"
#include "pzt/export/controller_export.hpp"
#include "pzt/export/targets.hpp"
#include "pzt/identify/stage_log.hpp"
#include "pzt/tune/tuner.hpp"

namespace pzt::cli {

namespace {

std::string Number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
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
  identify::LogReadOptions o;
  o.time_column = a.time_col;
  o.input_column = a.input_col;
  o.output_column = a.output_col;
  o.input_unit = a.input_unit;
  o.output_unit = a.output_unit;
  o.rate_Hz = a.rate_Hz;
  const identify::StageLog log = identify::ReadStageLog(a.logs.front(), o);
  double u_max = 0.0;
  for (double u : log.u_V) u_max = std::max(u_max, std::abs(u));
  char buf[64];
  std::snprintf(buf, sizeof buf, "step:amplitude=%.2g", 0.8 * u_max);
  return buf;
}

// The export formats in order; the first is verified: with a target, the target's format.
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

std::string ExtensionOf(const std::string& format) {
  if (format == "c-header") return "h";
  if (format == "ros2") return "ros2.yaml";
  return format;
}

}  // namespace

void PipelineOptions::Validate() const {
  if (logs.empty()) throw InvalidArgument("give the stage log to work on");
  if (out_dir.empty()) throw InvalidArgument("--out DIR is required");
  if (formats.empty()) throw InvalidArgument("--formats is empty; e.g. json,c-header");
  for (const std::string& format : SplitFormats(formats)) ParseExportFormat(format);
  tune::CreateTuner(tuner);
  ParseIndexKind(index);
  if (!u_limit.empty()) ParseRange(u_limit, "--u-limit");
  if (!scenario.empty()) ParseSignalSpec(scenario);
  if (!(ts_s > 0)) ThrowViolation("--ts", ts_s, "> 0");
  if (!target.empty()) CheckTargetName(target);
  ParseSampledStart(initial_state);
  if (multistart < 0) ThrowViolation("--multistart", multistart, ">= 0");
  if (budget <= 0) ThrowViolation("--budget", budget, "> 0");
}

PipelineResult RunPipeline(const PipelineOptions& a) {
  a.Validate();
  CreateOutputDirectory(a.out_dir, "--out");
  const std::string d = a.out_dir;
  const std::string fit = d + "/fit.json", gains = d + "/gains.json";
  const std::string scenario = a.scenario.empty() ? DefaultScenario(a) : a.scenario;
  PipelineResult result;

  std::vector<std::string> identify = {"identify"};
  identify.insert(identify.end(), a.logs.begin(), a.logs.end());
  const std::pair<const char*, const std::string*> read[] = {{"--time-col", &a.time_col},
                                                             {"--input-col", &a.input_col},
                                                             {"--output-col", &a.output_col},
                                                             {"--input-unit", &a.input_unit},
                                                             {"--output-unit", &a.output_unit}};
  for (const auto& [name, value] : read)
    if (!value->empty()) identify.insert(identify.end(), {name, *value});
  if (a.rate_Hz > 0) identify.insert(identify.end(), {"--rate", Number(a.rate_Hz)});
  for (const auto& v : a.validate) identify.insert(identify.end(), {"--validate", v});
  identify.insert(identify.end(), {"--multistart", std::to_string(a.multistart), "--out", fit,
                                   "--report", d + "/identify"});
  RunStep("identify the stage from its log", identify, &result);

  std::vector<std::string> tune = {"tune", "--tuner", a.tuner, "--index", a.index, "--plant", fit};
  if (!a.u_limit.empty()) tune.insert(tune.end(), {"--u-limit", a.u_limit});
  // With a target the tuners see the loop that target will run, at Ts, from the initial state.
  if (!a.target.empty())
    tune.insert(tune.end(),
                {"--target", a.target, "--ts", Number(a.ts_s), "--initial-state", a.initial_state});
  tune.insert(tune.end(), {"--scenario", scenario, "--budget", std::to_string(a.budget), "--seed",
                           std::to_string(a.seed), "--quiet", "--out", gains});
  RunStep(a.target.empty() ? "tune the hybrid controller on the fitted stage"
                           : "tune the hybrid controller for the " + a.target + " law at Ts",
          tune, &result);

  // The gains file carries the limits and controller options it was tuned with.
  RunStep("replay the tuned loop",
          {"simulate", "--plant", fit, "--gains", gains, "--signal", scenario, "--out",
           d + "/step_response.csv", "--json", d + "/simulate.json"},
          &result);

  bool first = true;
  for (const std::string& format : ExportOrder(a)) {
    const std::string file = "controller." + ExtensionOf(format);
    std::vector<std::string> args = {"export",   "--gains", gains,  "--plant",     fit,
                                     "--format", format,    "--ts", Number(a.ts_s)};
    if (first)
      args.insert(args.end(), {"--verify", "--scenario", scenario, "--initial-state",
                               a.initial_state, "--verification", d + "/verification.json"});
    args.insert(args.end(), {"--force", "--out", d + "/" + file});
    RunStep(first ? "export, and verify the discrete controller" : "export as " + format, args,
            &result);
    result.exported.push_back(file + " (" + format + ")");
    first = false;
  }

  WriteStepPlot(d + "/step_response.csv", d + "/step_response.png");
  result.report_file = d + "/report.md";
  WriteFileAtomically(result.report_file, PipelineReport(a, result));
  return result;
}

}  // namespace pzt::cli

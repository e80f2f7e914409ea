// pzt pipeline: pzt's whole job on one log. Identify the stage, tune its hybrid controller,
// export and verify the controller, and write a report a person reads in a minute.
//
// Each step runs the same subcommand a user would run by hand, as a child process of this
// program, and the report lists those commands: the pipeline is a worked example of using pzt
// on one's own stage, not a second implementation of it.

#include <sys/wait.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "loop_options.hpp"
#include "plot.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/core/json_io.hpp"
#include "pzt/core/table.hpp"
#include "pzt/export/controller_export.hpp"
#include "pzt/export/gains_file.hpp"
#include "pzt/export/targets.hpp"
#include "pzt/identify/stage_log.hpp"
#include "pzt/tune/tuner.hpp"

namespace pzt::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct PipelineArgs {
  std::vector<std::string> logs, validate;
  std::string time_col, input_col, output_col, input_unit, output_unit;
  double rate_Hz = 0.0;
  std::string tuner = "pso", index = "IAE", u_limit, formats = "json,c-header,ros2";
  std::string scenario;  // empty: a step to 80 % of the log's largest input
  int multistart = 10;
  long budget = 400;
  unsigned long seed = 1;
  double ts_s = 1e-4;
  std::string target;  // empty: tune the continuous loop
  std::string out_dir;
};

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct Step {
  std::string title, command;
};

// Runs `pzt ARGS`, stdout to `stdout_file` (if any); throws with the step's name on failure.
void RunPzt(const std::string& title, const std::string& args, const std::string& stdout_file,
            std::vector<Step>* steps) {
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  std::string cmd = Quote(self) + " " + args;
  steps->push_back({title, "pzt " + args});
  std::cerr << "pzt pipeline: " << title << ": pzt " << args << "\n";
  if (!stdout_file.empty()) cmd += " > " + Quote(stdout_file);
  const int status = std::system(cmd.c_str());
  if (WIFEXITED(status) && WEXITSTATUS(status) == 3)
    throw UnusableResult("pipeline step '" + title + "': the result is unusable (see above): pzt " +
                         args);
  if (status != 0)
    throw InvalidArgument("pipeline step '" + title + "' failed (exit status " +
                          std::to_string(WEXITSTATUS(status)) + "): pzt " + args);
}

std::string Fmt(double v, const char* f = "%.4g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

double Number(const json& j, const std::string& key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

void WriteStepPlot(const std::string& csv, const std::string& png) {
  const Table t = ReadTable(csv);
  const int tc = FindColumn(t, "t_s"), xc = FindColumn(t, "x_m"), uc = FindColumn(t, "u_V");
  Series x{"x", {}, {}}, u{"u applied", {}, {}};
  for (size_t i = 0; i < t.rows() && t.columns[tc][i] <= 0.02; ++i) {
    x.x.push_back(t.columns[tc][i] * 1e3);
    x.y.push_back(t.columns[xc][i] * 1e6);
    u.x.push_back(t.columns[tc][i] * 1e3);
    u.y.push_back(t.columns[uc][i]);
  }
  WritePng(png, {{"Tuned hybrid loop on the fitted stage: step response", "t [ms]", "x [um]", {x}},
                 {"Applied voltage", "t [ms]", "u [V]", {u}}});
}

// Gains within 1 % of their range from a bound: the optimum lies on (or against) the bound, and
// a wider bound may do better.
std::vector<std::string> GainsOnBounds(const GainsFile& g) {
  std::vector<std::string> out;
  const json& t = g.tuning;
  if (!t.contains("constraints") || !t["constraints"].contains("bounds")) return out;
  const json& b = t["constraints"]["bounds"];
  const std::pair<const char*, double> gains[] = {
      {"Kp", g.gains.kp}, {"Ki", g.gains.ki}, {"Kd", g.gains.kd}};
  for (const auto& [name, v] : gains) {
    if (!b.contains(name) || !b[name].is_array() || b[name].size() != 2) continue;
    const double lo = b[name][0].get<double>(), hi = b[name][1].get<double>();
    const double tol = 0.01 * (hi - lo);
    if (v >= hi - tol)
      out.push_back(std::string(name) + " = " + Fmt(v, "%.4g") + " is at its upper bound " +
                    Fmt(hi, "%.4g"));
    if (v <= lo + tol && lo != 0.0)
      out.push_back(std::string(name) + " = " + Fmt(v, "%.4g") + " is at its lower bound " +
                    Fmt(lo, "%.4g"));
  }
  return out;
}

std::string Report(const PipelineArgs& a, const json& fit, const GainsFile& gains_file,
                   const json& verification, const std::vector<Step>& steps,
                   const std::vector<std::string>& exported) {
  std::ostringstream r;
  r << "# pzt report\n\n";
  r << "Stage log: `" << a.logs.front() << "`";
  if (!a.validate.empty()) r << ", validated on `" << a.validate.front() << "`";
  r << ".\n\n## 1. The fitted stage\n\n";
  if (fit.contains("parameters")) {
    r << "| parameter | value | std. error |\n|---|---|---|\n";
    for (auto it = fit["parameters"].begin(); it != fit["parameters"].end(); ++it) {
      const double se =
          fit.contains("std_error") ? Number(fit["std_error"], it.key()) : std::nan("");
      const double v = it.value().get<double>();
      r << "| " << it.key() << " | " << Fmt(v, "%.6g") << " | "
        << (std::isfinite(se)
                ? Fmt(se, "%.3g") + (se > std::abs(v) ? " (not resolved by this log)" : "")
                : "fixed")
        << " |\n";
    }
  }
  auto fit_rows = [&](const char* key, const char* label) {
    if (!fit.contains(key)) return;
    for (const auto& l : fit[key])
      r << "- " << label << " `" << l.value("file", std::string("?")) << "`: RMSE "
        << Fmt(Number(l, "rmse_m") * 1e6, "%.4g") << " um, fit "
        << Fmt(Number(l, "fit_percent"), "%.2f") << " %\n";
  };
  r << "\n";
  fit_rows("logs", "fitted on");
  fit_rows("validation", "validated on");
  r << "\n";
  std::vector<std::string> plots;
  if (fs::exists(fs::path(a.out_dir) / "identify"))
    for (const auto& e : fs::directory_iterator(fs::path(a.out_dir) / "identify"))
      if (e.path().extension() == ".png") plots.push_back(e.path().filename().string());
  std::sort(plots.begin(), plots.end());
  for (const auto& p : plots) r << "![" << p << "](identify/" << p << ")\n\n";
  const json& gains = gains_file.tuning;
  r << "## 2. The tuned controller\n\n";
  r << "Tuner `" << gains.value("tuner", a.tuner) << "`, index " << gains.value("index", a.index)
    << ", cost " << Fmt(Number(gains, "cost"), "%.6g") << " after "
    << gains.value("evaluations", 0L) << " evaluations ("
    << gains.value("termination", std::string("?")) << ").\n\n";
  r << "| Kp [V/V] | Ki [1/s] | Kd [s] |\n|---|---|---|\n| " << Fmt(gains_file.gains.kp, "%.6g")
    << " | " << Fmt(gains_file.gains.ki, "%.6g") << " | " << Fmt(gains_file.gains.kd, "%.6g")
    << " |\n\n";
  for (const auto& b : GainsOnBounds(gains_file))
    r << "**" << b << "**: the optimum presses against the bound; widen --bounds to see "
      << "whether it moves.\n\n";
  if (gains.contains("step_metrics") && gains["step_metrics"].is_object()) {
    const json& s = gains["step_metrics"];
    r << "Step response: rise time " << Fmt(Number(s, "rise_time_ms")) << " ms, overshoot "
      << Fmt(Number(s, "overshoot_pct")) << " %, settling time "
      << Fmt(Number(s, "settling_time_ms")) << " ms.\n\n";
  }
  if (gains.contains("constraints"))
    r << "Constraints: `" << gains["constraints"].dump() << "`\n\n";
  r << "![step response](step_response.png)\n\n";
  r << "## 3. The exported controller\n\n";
  for (const auto& f : exported) r << "- `" << f << "`\n";
  if (!verification.is_null()) {
    r << "\nVerification at Ts = " << Fmt(Number(verification, "sample_time_s"))
      << " s: " << verification.value("index", std::string("IAE")) << " "
      << Fmt(Number(verification["continuous"], verification.value("index", std::string("IAE"))),
             "%.5g")
      << " (continuous) against "
      << Fmt(Number(verification["discrete"], verification.value("index", std::string("IAE"))),
             "%.5g")
      << " (the " << verification.value("target", std::string("pzt"))
      << " law, zero-order hold), a change of "
      << Fmt(Number(verification, "degradation_pct"), "%.1f") << " %; "
      << (verification.value("stable", false) ? "stable" : "UNSTABLE") << ".";
    if (verification.contains("suggested_sample_time_s"))
      r << " **More than 10 % lost: Ts = " << Fmt(Number(verification, "suggested_sample_time_s"))
        << " s holds the design** (or retune for the target: --target).";
    r << "\n";
    const json& u = verification["applied_voltage_V"];
    if (u.is_array() && u.size() == 2)
      r << "\nApplied voltage " << Fmt(u[0].get<double>()) << " to " << Fmt(u[1].get<double>())
        << " V";
    const json& ring = verification["ringing_after_arrival"]["discrete"];
    if (ring.is_object())
      r << "; after arrival it varies by " << Fmt(Number(ring, "total_variation_V"))
        << " V in total (" << Fmt(Number(ring, "peak_to_peak_V")) << " V peak to peak, RMS du/dt "
        << Fmt(Number(ring, "du_rms_V_per_s")) << " V/s)";
    r << ".\n";
    if (verification.contains("not_carried") && !verification["not_carried"].empty()) {
      r << "\nThe " << verification.value("target", std::string("pzt"))
        << " file cannot carry:\n\n";
      for (const auto& n : verification["not_carried"]) r << "- " << n.get<std::string>() << "\n";
    }
  }
  r << "\n## How this was made\n\nEach step is a pzt command you can run yourself:\n\n";
  for (const auto& s : steps) r << "1. " << s.title << ":\n\n       " << s.command << "\n\n";
  return r.str();
}

// Every option the later steps take, checked before the first step runs, so that a typo in
// --formats does not surface after identify and tune have filled half the directory.
void ValidateUpFront(const PipelineArgs& a) {
  if (a.logs.empty()) throw InvalidArgument("give the stage log to work on");
  if (a.out_dir.empty()) throw InvalidArgument("--out DIR is required");
  std::stringstream formats(a.formats);
  for (std::string format; std::getline(formats, format, ',');) ParseExportFormat(format);
  if (a.formats.empty()) throw InvalidArgument("--formats is empty; e.g. json,c-header");
  tune::CreateTuner(a.tuner);
  ParseIndexKind(a.index);
  if (!a.u_limit.empty()) ParseRange(a.u_limit, "--u-limit");
  if (!a.scenario.empty()) ParseSignalSpec(a.scenario);
  if (!(a.ts_s > 0)) ThrowViolation("--ts", a.ts_s, "> 0");
  if (!a.target.empty()) CheckTargetName(a.target);
}

void Run(const PipelineArgs& a) {
  ValidateUpFront(a);
  CreateOutputDirectory(a.out_dir, "--out");
  const std::string d = a.out_dir;
  std::vector<Step> steps;

  std::string read;
  auto opt = [&](const char* name, const std::string& v) {
    if (!v.empty()) read += std::string(" ") + name + " " + Quote(v);
  };
  opt("--time-col", a.time_col);
  opt("--input-col", a.input_col);
  opt("--output-col", a.output_col);
  opt("--input-unit", a.input_unit);
  opt("--output-unit", a.output_unit);
  if (a.rate_Hz > 0) read += " --rate " + Fmt(a.rate_Hz, "%.17g");
  // The tuning scenario: unless given, a step to 80 % of the largest voltage the log applies,
  // so that tuning stays in the range the fit has seen.
  std::string scenario = a.scenario;
  if (scenario.empty()) {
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
    scenario = "step:amplitude=" + Fmt(0.8 * u_max, "%.2g");
  }
  std::string identify = "identify";
  for (const auto& l : a.logs) identify += " " + Quote(l);
  identify += read;
  for (const auto& v : a.validate) identify += " --validate " + Quote(v);
  identify += " --multistart " + std::to_string(a.multistart);
  identify += " --out " + Quote(d + "/fit.json") + " --report " + Quote(d + "/identify");
  RunPzt("identify the stage from its log", identify, "", &steps);

  const std::string limit = a.u_limit.empty() ? "" : " --u-limit " + Quote(a.u_limit);
  // With --target the tuners see the loop that target will run, at --ts.
  const std::string target =
      a.target.empty() ? "" : " --target " + Quote(a.target) + " --ts " + Fmt(a.ts_s, "%.17g");
  RunPzt(a.target.empty() ? "tune the hybrid controller on the fitted stage"
                          : "tune the hybrid controller for the " + a.target + " law at Ts",
         "tune --tuner " + Quote(a.tuner) + " --index " + Quote(a.index) + " --plant " +
             Quote(d + "/fit.json") + limit + target + " --scenario " + Quote(scenario) +
             " --budget " + std::to_string(a.budget) + " --seed " + std::to_string(a.seed) +
             " --quiet --out " + Quote(d + "/gains.json"),
         "", &steps);

  RunPzt("replay the tuned loop",
         "simulate --plant " + Quote(d + "/fit.json") + " --gains " + Quote(d + "/gains.json") +
             limit + " --signal " + Quote(scenario) + " --out " + Quote(d + "/step_response.csv"),
         d + "/simulate.json", &steps);

  // The first format is verified; with --target, the target's format goes first.
  std::vector<std::string> format_list;
  {
    std::stringstream formats(a.formats);
    for (std::string f; std::getline(formats, f, ',');) format_list.push_back(f);
    const std::string verified = a.target == "pzt" ? "" : a.target;
    const auto it = std::find(format_list.begin(), format_list.end(), verified);
    if (!verified.empty() && it == format_list.end())
      format_list.insert(format_list.begin(), verified);
    if (it != format_list.end()) std::rotate(format_list.begin(), it, it + 1);
  }
  std::vector<std::string> exported;
  bool first = true;
  for (const std::string& format : format_list) {
    const std::string ext = format == "c-header" ? "h" : (format == "ros2" ? "ros2.yaml" : format);
    const std::string file = d + "/controller." + ext;
    RunPzt(first ? "export, and verify the discrete controller" : "export as " + format,
           "export --gains " + Quote(d + "/gains.json") + " --plant " + Quote(d + "/fit.json") +
               " --format " + Quote(format) + " --ts " + Fmt(a.ts_s, "%.17g") +
               (first ? " --verify --scenario " + Quote(scenario) : "") + " --force --out " +
               Quote(file),
           first ? d + "/verification.json" : "", &steps);
    exported.push_back("controller." + ext + " (" + format + ")");
    first = false;
  }

  WriteStepPlot(d + "/step_response.csv", d + "/step_response.png");
  const json verification =
      fs::exists(d + "/verification.json") ? ReadJsonFile(d + "/verification.json") : json();
  WriteFileAtomically(d + "/report.md",
                      Report(a, ReadJsonFile(d + "/fit.json"), ReadGainsFile(d + "/gains.json"),
                             verification, steps, exported));
  std::cout << "pzt pipeline: report in " << d << "/report.md\n";
}

}  // namespace

void RegisterPipeline(CLI::App& app) {
  auto a = std::make_shared<PipelineArgs>();
  CLI::App* c = app.add_subcommand(
      "pipeline",
      "pzt's whole job on a stage log: identify the stage, tune its hybrid controller, export and\n"
      "verify the discrete controller, and write DIR/report.md with plots. Each step runs the\n"
      "pzt command a user would run, and the report lists those commands.");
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
  c->add_option("--formats", a->formats, "Export formats, comma-separated")->capture_default_str();
  c->add_option("--out", a->out_dir, "Output directory")->required();
  SetAction(c, [a] { Run(*a); });
}

}  // namespace pzt::cli

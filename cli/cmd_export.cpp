// pzt export: tuned gains into controller configs, discretised and verified.

#include <filesystem>
#include <iostream>
#include <limits>

#include "commands.hpp"
#include "loop_options.hpp"
#include "option_group.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/export/controller_export.hpp"
#include "pzt/export/export_job.hpp"
#include "pzt/export/verify.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/signal_spec.hpp"
#include "pzt/io/table.hpp"
#include "tune_target.hpp"

namespace pzt::cli {

namespace {

struct ExportArgs {
  std::string gains_file, format, out, plant_file, check_file;
  double ts_s = DiscretizationOptions{}.sample_time_s;
  std::string integral_method = "tustin", derivative_method = "backward-euler";
  double tf_s = 0.0;  // 0: the documented default
  std::string unit = "um", dof = "stage_x", mode, observer_drive, anti_windup, u_limit;
  std::string ros_distro = RosDistroName(kDefaultRosDistro);
  bool error_previous_target = false, computation_delay = false;
  bool force = false, verify = false;
  std::string verification_file;
  std::string scenario, index = "IAE";
  std::string initial_state = SampledStartName(VerifyOptions{}.initial_state);
  double t_end_s = 1.0;
  double max_degradation_pct = 50.0;
};

void Check(const std::string& path) {
  const ReadBack r = ReadExportFile(path);
  nlohmann::json j = {{"file", path}, {"format", r.format}};
  j.update(ReadBackToJson(r));
  std::cout << j.dump(2) << "\n";
}

ExportSettings BuildSettings(const ExportArgs& a, CLI::App* command) {
  ExportSettings s;
  s.sample_time_s = a.ts_s;
  s.integral_method = ParseDiscreteMethod(a.integral_method);
  s.derivative_method = ParseDiscreteMethod(a.derivative_method);
  if (a.tf_s < 0) ThrowViolation("--tf", a.tf_s, ">= 0");
  s.derivative_filter_s = a.tf_s;
  s.unit = ParseLengthUnit(a.unit);
  s.dof = a.dof;
  s.ros_distro = ParseRosDistro(a.ros_distro);
  s.linuxcnc_error_previous_target = a.error_previous_target;
  if (command->count("--mode")) s.mode = ParseLoopMode(a.mode);
  if (command->count("--observer-drive")) s.observer_drive = ParseObserverDrive(a.observer_drive);
  if (command->count("--anti-windup")) s.anti_windup = ParseAntiWindup(a.anti_windup);
  if (command->count("--u-limit")) s.u_limit_V = ParseRange(a.u_limit, "--u-limit");
  if (!a.plant_file.empty()) s.plant = ReadStageFile(a.plant_file);
  if (!a.scenario.empty()) s.reference = ParseSignalSpec(a.scenario);
  s.t_end_s = a.t_end_s;
  return s;
}

void Run(const ExportArgs& a, CLI::App* command) {
  if (!a.check_file.empty()) return Check(a.check_file);
  if (a.gains_file.empty()) throw InvalidArgument("--gains is required (or --check FILE)");
  if (a.format.empty()) throw InvalidArgument("--format is required: " + ExportFormatNames());
  if (a.out.empty()) throw InvalidArgument("--out is required");
  if (!a.verification_file.empty() && !a.verify)
    throw InvalidArgument("--verification FILE records a verification: add --verify");
  const ExportFormatInfo& format = FindExportFormat(a.format);
  if (std::filesystem::exists(a.out) && !a.force)
    throw InvalidArgument(a.out + " exists; pass --force to replace it");
  const GainsFile gains = ReadGainsFile(a.gains_file);
  ExportPlan plan = PlanExport(gains, a.gains_file, BuildSettings(a, command));
  // Formats that run the same law (json, yaml, matlab, c-header, ... all run pzt's) need no
  // warning: only a different law does.
  if (gains.target.is_object() && gains.target.contains("format") &&
      gains.target["format"].is_string()) {
    const std::string tuned = gains.target["format"].get<std::string>();
    std::string tuned_law = tuned;  // an unknown name: a law of its own
    if (tuned != "pzt") {
      try {
        tuned_law = FindExportFormat(tuned).target_law;
      } catch (const InvalidArgument&) {
      }
    }
    if (tuned_law != format.target_law)
      plan.warnings.push_back("the gains were tuned for the " + tuned + " law, not " + format.name +
                              "'s");
  }
  for (const auto& w : plan.warnings) std::cerr << "pzt: warning: " << w << "\n";

  std::vector<std::pair<std::string, std::string>> outputs;
  std::string unusable;  // why the verified file is not usable (exit 3)
  // A format whose law cannot hold this controller is refused before anything runs.
  RequireFormatHolds(format, plan.spec);
  if (a.verify) {
    VerifyOptions v;
    v.scenario = plan.reference;
    v.t_end_s = a.t_end_s;
    v.index = ParseIndexKind(a.index);
    v.target = format.name;
    v.computation_delay = a.computation_delay;
    v.initial_state = ParseSampledStart(a.initial_state);
    const VerifyResult r = VerifyExport(plan.spec, plan.plant, v);
    const nlohmann::json j = VerificationToJson(r, v, a.ts_s);
    plan.spec.tuning["verification"] = j;
    std::cout << j.dump(2) << "\n";
    for (const auto& w : r.warnings) std::cerr << "pzt: warning: " << w << "\n";
    if (!a.verification_file.empty()) outputs.emplace_back(a.verification_file, j.dump(2) + "\n");
    unusable = VerifiedExportProblem(r, v, a.max_degradation_pct);
  }
  outputs.emplace_back(a.out, RenderExport(format.name, plan.spec));
  WriteFilesAtomically(outputs);
  std::cerr << "pzt: wrote " << a.out << " (" << format.name << ")\n";
  // Written for inspection, but not usable as verified: exit 3.
  if (!unusable.empty()) throw UnusableResult(unusable);
}

}  // namespace

void RegisterExport(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  CLI::App* c = app.add_subcommand("export", CommandHelp("export"));
  const OptionGroup options(c, "");
  c->add_option("--gains", a->gains_file, "Gains JSON with Kp, Ki, Kd (on the error in volts)");
  std::string formats;
  for (const ExportFormatInfo& f : ExportFormats())
    formats += "\n  " + f.name + " (." + f.extension + "): " + f.summary;
  c->add_option("--format", a->format, "The file's format:" + formats);
  c->add_option("--out", a->out, "Output file (written atomically)");
  c->add_flag("--force", a->force, "Replace --out if it exists");
  c->add_option("--check", a->check_file,
                "Read an exported file back and print its gains, d, Ts, limits, anti-windup and "
                "derivative filter (from the format's own fields)");
  options.Add("--ts", a->ts_s, "Controller sample period [s]");
  options.Add("--integral-method", a->integral_method,
              JoinNames(kDiscreteMethodOptionNames, ", ", " or ") + " (MATLAB IFormula)");
  options.Add("--derivative-method", a->derivative_method,
              JoinNames(kDiscreteMethodOptionNames, ", ", " or ") + " (MATLAB DFormula)");
  c->add_option("--tf", a->tf_s,
                "Derivative filter time constant [s]; 0 = default Tf = Ts, with a warning");
  options.Add("--unit", a->unit,
              "Controller's displacement unit: " + JoinNames(kLengthUnitNames, ", ", " or ") +
                  " (LinuxCNC machine units)");
  options.Add("--ros-distro", a->ros_distro,
              "ROS 2 distribution of the ros2 file: " + JoinNames(kRosDistroNames, ", ", " or "));
  c->add_flag("--error-previous-target", a->error_previous_target,
              "linuxcnc: set pid.N.error-previous-target (error against the previous command, "
              "as motion's following error; one sample late)");
  c->add_flag("--computation-delay", a->computation_delay,
              "--verify: the command of a sample is applied one sample later");
  options.Add("--dof", a->dof, "Joint / dof name in the ros2 file");
  c->add_option("--plant", a->plant_file,
                "Stage parameters or fit.json (default: the gains file's plant, else the thesis')");
  c->add_option("--mode", a->mode,
                "Controller: feedforward, pid or hybrid (default: the gains file's)");
  c->add_option("--observer-drive", a->observer_drive,
                JoinNames(kObserverDriveNames, ", ", " or ") + " (default: the gains file's)");
  c->add_option("--u-limit", a->u_limit,
                "Output limits LO:HI [V] (default: the limits the gains were tuned with)");
  c->add_option("--anti-windup", a->anti_windup,
                JoinNames(kAntiWindupNames, ", ", " or ") + " (default: the gains file's)");
  c->add_flag("--verify", a->verify, "Simulate the exported discrete controller on the plant");
  c->add_option("--verification", a->verification_file,
                "With --verify: also write the verification record (printed on stdout) to this "
                "JSON file");
  c->add_option("--scenario", a->scenario,
                "Verification reference (default: the gains file's tuning scenario, else an 80 V "
                "step); also the reference range the ros2 clamps hold for");
  options.Add("--t-end", a->t_end_s, "Verification horizon [s]");
  options.Add("--index", a->index, "Index compared by --verify");
  options.Add("--max-degradation", a->max_degradation_pct,
              "--verify: exit 3 (the file is still written) when the index degrades by more "
              "than this many percent under the target's law, or the loop is unstable; the "
              "warning comes at 10 %");
  AddInitialStateOption(c, &a->initial_state, "");
  SetAction(c, [a, c] { Run(*a, c); });
}

}  // namespace pzt::cli

// pzt export: tuned gains into controller configs, discretised and verified.

#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "loop_options.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/core/json_io.hpp"
#include "pzt/core/table.hpp"
#include "pzt/export/controller_export.hpp"
#include "pzt/export/verify.hpp"

namespace pzt::cli {

namespace {

struct ExportArgs {
  std::string gains_file, format, out, plant_file, check_file;
  double ts_s = DiscretizationOptions{}.sample_time_s;
  std::string integral_method = "tustin", derivative_method = "backward-euler";
  double tf_s = 0.0;  // 0: the documented default
  std::string unit = "um", dof = "stage_x", mode = "hybrid", observer_drive = "reference";
  std::string u_limit;
  bool force = false, verify = false;
  std::string scenario = "step:amplitude=80", index = "IAE";
  double t_end_s = 1.0;
};

void Check(const std::string& path) {
  const ReadBack r = ReadExportFile(path);
  nlohmann::json j = {{"file", path},
                      {"format", ExportFormatName(r.format)},
                      {"gains_on_error_in_V", GainsToJson(r.gains_V)},
                      {"d_m_per_V", r.d_m_per_V},
                      {"sample_time_s", r.sample_time_s}};
  std::cout << j.dump(2) << "\n";
}

void Run(const ExportArgs& a) {
  if (!a.check_file.empty()) return Check(a.check_file);
  if (a.gains_file.empty()) throw InvalidArgument("--gains is required (or --check FILE)");
  if (a.format.empty())
    throw InvalidArgument("--format is required: json, yaml, ros2, linuxcnc, matlab, c-header");
  if (a.out.empty()) throw InvalidArgument("--out is required");
  const ExportFormat format = ParseExportFormat(a.format);
  if (std::filesystem::exists(a.out) && !a.force)
    throw InvalidArgument(a.out + " exists; pass --force to replace it");

  const GainsFile gains = ReadGainsFile(a.gains_file);
  StageParams plant = gains.has_plant ? gains.plant : StageParams{};
  if (!a.plant_file.empty()) plant = StageFromJson(ReadJsonFile(a.plant_file), a.plant_file);
  ControllerOptions controller;
  controller.mode = ParseLoopMode(a.mode);
  controller.observer_drive = ParseObserverDrive(a.observer_drive);
  if (!a.u_limit.empty())
    std::tie(controller.u_min_V, controller.u_max_V) = ParseRange(a.u_limit, "--u-limit");
  DiscretizationOptions disc;
  disc.sample_time_s = a.ts_s;
  disc.integral_method = ParseDiscreteMethod(a.integral_method);
  disc.derivative_method = ParseDiscreteMethod(a.derivative_method);
  if (a.tf_s < 0) ThrowViolation("--tf", a.tf_s, ">= 0");
  if (a.tf_s > 0) disc.derivative_filter_s = a.tf_s;

  ExportSpec spec;
  spec.design = DesignDiscreteController(controller, gains.gains, plant, disc);
  spec.unit = ParseErrorUnit(a.unit);
  if (spec.unit == ErrorUnit::kVolt)
    throw InvalidArgument("--unit is the controller's displacement unit: m or um");
  spec.dof = a.dof;
  spec.source = a.gains_file;
  spec.tuning = gains.tuning;
  if (a.tf_s == 0 && gains.gains.kd != 0)
    std::cerr << "pzt: warning: the discrete derivative needs a filter; using the default Tf = "
              << spec.design.derivative_filter_s << " s (one sample); set --tf to choose\n";

  if (a.verify) {
    VerifyOptions v;
    v.scenario = ParseSignalSpec(a.scenario);
    v.t_end_s = a.t_end_s;
    v.index = ParseIndexKind(a.index);
    const VerifyResult r = VerifyDiscreteDesign(spec.design, plant, v);
    nlohmann::json j;
    j["sample_time_s"] = a.ts_s;
    j["index"] = IndexName(v.index);
    j["continuous"] = IndicesToJson(r.continuous);
    j["discrete"] = IndicesToJson(r.discrete);
    j["degradation_pct"] = 100 * r.degradation;
    j["stable"] = r.stable;
    if (r.has_step_info) {
      j["continuous_step_metrics"] = StepInfoToJson(r.continuous_step);
      j["discrete_step_metrics"] = StepInfoToJson(r.discrete_step);
    }
    if (r.suggested_sample_time_s > 0) j["suggested_sample_time_s"] = r.suggested_sample_time_s;
    spec.tuning["verification"] = j;
    std::cout << j.dump(2) << "\n";
    for (const auto& w : r.warnings) std::cerr << "pzt: warning: " << w << "\n";
  }
  WriteFileAtomically(a.out, RenderExport(format, spec));
  std::cerr << "pzt: wrote " << a.out << " (" << ExportFormatName(format) << ")\n";
}

}  // namespace

void RegisterExport(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  CLI::App* c = app.add_subcommand(
      "export",
      "Export tuned gains (gains.json of 'pzt tune') into a controller's config file, converted\n"
      "to the controller's displacement unit and discretised at its sample time. --verify runs\n"
      "the continuous plant under the exported discrete controller and compares it with the\n"
      "continuous design. --check FILE reads an exported file back and prints its gains.");
  c->add_option("--gains", a->gains_file, "Gains JSON with Kp, Ki, Kd (on the error in volts)");
  c->add_option("--format", a->format, "json, yaml, ros2, linuxcnc, matlab or c-header");
  c->add_option("--out", a->out, "Output file (written atomically)");
  c->add_flag("--force", a->force, "Replace --out if it exists");
  c->add_option("--check", a->check_file, "Read an exported file back and print its gains");
  c->add_option("--ts", a->ts_s, "Controller sample period [s]")->capture_default_str();
  c->add_option("--integral-method", a->integral_method,
                "forward-euler, backward-euler or tustin (MATLAB IFormula)")
      ->capture_default_str();
  c->add_option("--derivative-method", a->derivative_method,
                "forward-euler, backward-euler or tustin (MATLAB DFormula)")
      ->capture_default_str();
  c->add_option("--tf", a->tf_s,
                "Derivative filter time constant [s]; 0 = default Tf = Ts, with a warning");
  c->add_option("--unit", a->unit, "Controller's displacement unit: m or um")
      ->capture_default_str();
  c->add_option("--dof", a->dof, "Joint / dof name in the ros2 file")->capture_default_str();
  c->add_option("--plant", a->plant_file,
                "Stage parameters or fit.json (default: the gains file's plant, else the thesis')");
  c->add_option("--mode", a->mode, "Controller: feedforward, pid or hybrid")->capture_default_str();
  c->add_option("--observer-drive", a->observer_drive, "reference or applied")
      ->capture_default_str();
  c->add_option("--u-limit", a->u_limit, "Output limits LO:HI [V]");
  c->add_flag("--verify", a->verify, "Simulate the exported discrete controller on the plant");
  c->add_option("--scenario", a->scenario, "Verification reference signal")->capture_default_str();
  c->add_option("--t-end", a->t_end_s, "Verification horizon [s]")->capture_default_str();
  c->add_option("--index", a->index, "Index compared by --verify")->capture_default_str();
  SetAction(c, [a] { Run(*a); });
}

}  // namespace pzt::cli

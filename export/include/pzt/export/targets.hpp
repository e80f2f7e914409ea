#pragma once
// What each consumer of an exported file runs. A target's parameters are computed once from
// the design (the renderer writes them, the target's law runs them), so the file and the
// verified law cannot drift apart. The laws are transcriptions of the consumers' sources:
//   pzt, json, yaml, matlab, c-header: DiscreteController (discrete.hpp)
//   ros2:     ros2_controllers pid_controller + control_toolbox Pid, per distribution
//   linuxcnc: LinuxCNC hal/components/pid.c (+ a sum2 offset for asymmetric limits)

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "pzt/core/named_values.hpp"
#include "pzt/core/sampled_data.hpp"
#include "pzt/export/consumer_settings.hpp"
#include "pzt/export/discrete.hpp"

namespace pzt {

struct ExportSpec;

// One dof of pid_controller: gains in the controller's unit, clamps in V.
struct Ros2Parameters {
  RosDistro distro = kDefaultRosDistro;
  double p = 0, i = 0, d = 0;   // V/unit, V/(unit s), V s/unit
  double feedforward_gain = 0;  // V/unit, times the reference, added after the clamp
  // jazzy/kilted: clamp of p e + i + d e' [V]; humble has none (infinite here).
  double u_clamp_min = 0, u_clamp_max = 0;
  double i_clamp_min = 0, i_clamp_max = 0;  // [V] on the integral term
  std::string antiwindup_strategy;          // jazzy/kilted: none, conditional_integration, ...
  bool antiwindup = false;                  // humble: clamp the integrated error itself
  double tracking_time_constant_s = 0;      // back_calculation
  // The clamps keep the total voltage ff + clamp(pid) inside the tuned limits for references
  // u_ref in [reference_min_V, reference_max_V]; false when they cannot (humble, one-sided).
  bool total_within_limits = false;
  double reference_min_V = 0, reference_max_V = 0;
};
Ros2Parameters Ros2ParametersFor(const ExportSpec& spec);

// One pid.N of LinuxCNC, in machine units, followed by sum2 (out = pid.output + offset_V).
struct LinuxCncParameters {
  double p = 0, i = 0, d = 0, ff0 = 0;  // V/unit, V/(unit s), V s/unit, V/unit
  double bias_V = 0, max_output_V = 0;  // pid's symmetric clamp (0 = none) around -bias
  double offset_V = 0;                  // sum2 offset: limits [offset - max, offset + max]
  bool error_previous_target = false;   // pid.N.error-previous-target
};
LinuxCncParameters LinuxCncParametersFor(const ExportSpec& spec);

// A target's control law, sample by sample.
class TargetLaw {
 public:
  virtual ~TargetLaw() = default;
  // Reference u_ref [V] and measured displacement [m] at a sample instant; returns the
  // voltage the target commands (the amplifier may clamp it further).
  virtual double Step(double u_ref_V, double y_m) = 0;
};

class PztLaw : public TargetLaw {
 public:
  explicit PztLaw(const DiscreteControllerDesign& design) : controller_(design) {}
  double Step(double u_ref_V, double y_m) override { return controller_.Step(u_ref_V, y_m); }

 private:
  DiscreteController controller_;
};

// pid_controller's update: feedforward_gain * reference + Pid::compute_command(error, Ts),
// the error and the reference in the controller's unit (unit_per_V = d x unit per metre).
// The Pid starts with p_error_last = 0 and i = 0 (as after activation).
class Ros2Law : public TargetLaw {
 public:
  Ros2Law(const Ros2Parameters& params, double unit_per_V, double unit_per_m, double sample_time_s);
  double Step(double u_ref_V, double y_m) override;

 private:
  Ros2Parameters p_;
  double unit_per_V_, unit_per_m_, ts_;
  double error_last_ = 0, integral_ = 0;  // humble: integrated error; else the i term [V]
};

// calc_pid of pid.c with enable = 1, deadband and error limits 0, FF1-FF3 = 0, then sum2.
// prev_cmd and prev_fb start at 0 (the component's zeroed memory).
class LinuxCncLaw : public TargetLaw {
 public:
  LinuxCncLaw(const LinuxCncParameters& params, double unit_per_V, double unit_per_m,
              double sample_time_s);
  double Step(double u_ref_V, double y_m) override;

 private:
  LinuxCncParameters p_;
  double unit_per_V_, unit_per_m_, ts_;
  double error_i_ = 0, prev_cmd_ = 0, prev_fb_ = 0, limit_state_ = 0;
};

// "pzt" and every export format's name (ExportFormats()).
const std::vector<std::string>& TargetNames();
// The targets grouped by the law they run, for --help: "pzt (json, yaml, ...), ros2 or
// linuxcnc"; before_formats goes before each group's formats ("= ").
std::string TargetNamesByLaw(const std::string& before_formats = "");
// Throws InvalidArgument naming the valid targets unless `name` is one.
void CheckTargetName(const std::string& name);

// The law of the consumer of a target ("pzt" = the discrete controller; a format: its
// registered target_law).
std::unique_ptr<TargetLaw> MakeTargetLaw(const std::string& target, const ExportSpec& spec);

// What the target commanded over a run, before the amplifier's clamp.
struct CommandRecord {
  double min_V = std::numeric_limits<double>::infinity();
  double max_V = -std::numeric_limits<double>::infinity();
  long samples = 0, beyond_limits = 0;  // samples commanding outside [u_min, u_max]
};

// A command beyond [lo, hi] by more than rounding (1e-9 relative): a law that computes
// 80.00000000000001 + 40 against a 120 V limit holds it.
bool BeyondLimits(double command_V, double lo_V, double hi_V);

// The target's law as the stage sees it: its command, one sample late with computation_delay
// (0 V, the stage at rest, over the first sample), clamped to the design's limits by the
// amplifier. `record` (optional) collects the commands before the clamp.
SampledController DeployedLaw(const std::string& target, const ExportSpec& spec,
                              bool computation_delay,
                              std::shared_ptr<CommandRecord> record = nullptr);

// What the target's file cannot carry of the design, in words (empty: everything).
std::vector<std::string> NotCarried(const std::string& target, const ExportSpec& spec);

}  // namespace pzt

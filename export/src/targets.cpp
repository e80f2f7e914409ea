#include "pzt/export/targets.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "number_text.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/export/controller_export.hpp"

namespace pzt {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// u_ref range the clamps must hold for: the spec's, else from rest (0 V) to the upper limit.
std::pair<double, double> ReferenceRange(const ExportSpec& s) {
  const auto& c = s.design.controller;
  double lo = s.reference_min_V, hi = s.reference_max_V;
  if (std::isnan(lo)) lo = 0.0;
  if (std::isnan(hi)) hi = std::isfinite(c.u_max_V) ? c.u_max_V : 0.0;
  return {std::min(lo, hi), std::max(lo, hi)};
}
}  // namespace

std::string RosDistroName(RosDistro d) { return NameOf(kRosDistroNames, d); }
RosDistro ParseRosDistro(const std::string& name) {
  return ParseName(kRosDistroNames, "ROS 2 distribution", name);
}
std::string LengthUnitName(LengthUnit u) { return NameOf(kLengthUnitNames, u); }
LengthUnit ParseLengthUnit(const std::string& name) {
  return ParseName(kLengthUnitNames, "displacement unit", name);
}

double LengthUnitPerMetre(LengthUnit u) {
  switch (u) {
    case LengthUnit::kMetre:
      return 1.0;
    case LengthUnit::kMicrometre:
      return 1e6;
    case LengthUnit::kMillimetre:
      return 1e3;
    case LengthUnit::kInch:
      return 1.0 / 0.0254;
  }
  return 1.0;
}

Ros2Parameters Ros2ParametersFor(const ExportSpec& s) {
  const auto& d = s.design;
  const auto& c = d.controller;
  const double f = ErrorFactor(s);
  Ros2Parameters r;
  r.distro = s.ros_distro;
  r.p = d.gains.kp / f;
  r.i = d.gains.ki / f;
  r.d = d.gains.kd / f;
  r.feedforward_gain = c.mode == LoopMode::kPid ? 0.0 : 1.0 / f;
  // pid_controller adds the feedforward after the Pid's clamp, so the clamp leaves room for it
  // over the reference range: ff + [lo, hi] inside [u_min, u_max] for every ff in the range.
  const auto [ref_lo, ref_hi] = ReferenceRange(s);
  r.reference_min_V = ref_lo;
  r.reference_max_V = ref_hi;
  const double ff_lo = c.mode == LoopMode::kPid ? 0.0 : ref_lo;
  const double ff_hi = c.mode == LoopMode::kPid ? 0.0 : ref_hi;
  double lo = c.u_min_V - ff_lo, hi = c.u_max_V - ff_hi;
  if (c.Saturates() && !(lo < hi))
    throw InvalidArgument(
        "the ros2 export cannot keep the voltage inside the limits: pid_controller adds the "
        "feedforward (" +
        render::Num(ff_lo) + " to " + render::Num(ff_hi) +
        " V over the reference range) after the clamp, and the limits leave no room for the "
        "PID; export with --mode pid or narrow the reference range");
  const bool humble = r.distro == RosDistro::kHumble;
  r.u_clamp_min = humble ? -kInf : lo;
  r.u_clamp_max = humble ? kInf : hi;
  // Humble's i clamp defaults to 0 (no integral at all): always written, as the PID's room.
  // control_toolbox's AntiWindupStrategy (jazzy, kilted) refuses i_min > 0 or i_max < 0 and
  // pid_controller then fails to configure; the integral starts at 0, so its room always holds
  // 0 (the output clamp still keeps the PID inside [lo, hi]).
  r.i_clamp_min = std::min(lo, 0.0);
  r.i_clamp_max = std::max(hi, 0.0);
  r.total_within_limits = !humble && std::isfinite(c.u_min_V) && std::isfinite(c.u_max_V);
  switch (c.anti_windup) {
    case AntiWindup::kNone:
      r.antiwindup_strategy = "none";
      break;
    case AntiWindup::kClamping:
      r.antiwindup_strategy = "conditional_integration";
      break;
    case AntiWindup::kBackCalculation:
      r.antiwindup_strategy = "back_calculation";
      r.tracking_time_constant_s = TrackingTime(c, d.gains.ki, d.gains.kd);
      break;
  }
  r.antiwindup = humble && c.anti_windup != AntiWindup::kNone;
  return r;
}

LinuxCncParameters LinuxCncParametersFor(const ExportSpec& s) {
  const auto& d = s.design;
  const auto& c = d.controller;
  const double f = ErrorFactor(s);
  LinuxCncParameters p;
  p.p = d.gains.kp / f;
  p.i = d.gains.ki / f;
  p.d = d.gains.kd / f;
  p.ff0 = c.mode == LoopMode::kPid ? 0.0 : 1.0 / f;
  p.error_previous_target = s.linuxcnc_error_previous_target;
  if (c.Saturates()) {
    if (!std::isfinite(c.u_min_V) || !std::isfinite(c.u_max_V))
      throw InvalidArgument(
          "the linuxcnc export needs both voltage limits: pid's maxoutput clamps symmetrically "
          "(and its anti-windup acts only there), so a one-sided limit cannot be carried; give "
          "--u-limit LO:HI");
    // pid clamps bias + ... to +-max_output; sum2 adds the offset back: the output is clamped
    // to [u_min, u_max] and pid's anti-windup sees both limits.
    p.offset_V = 0.5 * (c.u_max_V + c.u_min_V);
    p.max_output_V = 0.5 * (c.u_max_V - c.u_min_V);
    p.bias_V = -p.offset_V;
  }
  return p;
}

Ros2Law::Ros2Law(const Ros2Parameters& params, double unit_per_V, double unit_per_m,
                 double sample_time_s)
    : p_(params), unit_per_V_(unit_per_V), unit_per_m_(unit_per_m), ts_(sample_time_s) {}

double Ros2Law::Step(double u_ref_V, double y_m) {
  const double reference = u_ref_V * unit_per_V_, state = y_m * unit_per_m_;
  const double error = reference - state;
  const double error_dot = (error - error_last_) / ts_;
  error_last_ = error;
  double pid = 0.0;
  if (p_.distro == RosDistro::kHumble) {
    // control_toolbox (humble) Pid::computeCommand: the error is integrated first.
    integral_ += ts_ * error;
    if (p_.antiwindup && p_.i != 0) {
      // By value: std::minmax of two temporaries returns references to them.
      const double a = p_.i_clamp_min / p_.i, b = p_.i_clamp_max / p_.i;
      integral_ = std::clamp(integral_, std::min(a, b), std::max(a, b));
    }
    double i_term = p_.i * integral_;
    if (!p_.antiwindup) i_term = std::clamp(i_term, p_.i_clamp_min, p_.i_clamp_max);
    pid = p_.p * error + i_term + p_.d * error_dot;
  } else {
    // control_toolbox (jazzy, kilted) Pid::compute_command: the i term of the previous
    // samples, the clamp, then the integration (error_deadband 0).
    const double unsaturated = p_.p * error + integral_ + p_.d * error_dot;
    pid = std::clamp(unsaturated, p_.u_clamp_min, p_.u_clamp_max);
    if (error != 0.0) {
      if (p_.antiwindup_strategy == "back_calculation" && p_.i != 0)
        integral_ += ts_ * (p_.i * error + (pid - unsaturated) / p_.tracking_time_constant_s);
      else if (p_.antiwindup_strategy == "conditional_integration") {
        if (!(pid != unsaturated && error * unsaturated > 0)) integral_ += ts_ * p_.i * error;
      } else if (p_.antiwindup_strategy == "none")
        integral_ += ts_ * p_.i * error;
    }
    integral_ = std::clamp(integral_, p_.i_clamp_min, p_.i_clamp_max);
  }
  return p_.feedforward_gain * reference + pid;
}

LinuxCncLaw::LinuxCncLaw(const LinuxCncParameters& params, double unit_per_V, double unit_per_m,
                         double sample_time_s)
    : p_(params), unit_per_V_(unit_per_V), unit_per_m_(unit_per_m), ts_(sample_time_s) {}

double LinuxCncLaw::Step(double u_ref_V, double y_m) {
  const double command = u_ref_V * unit_per_V_, feedback = y_m * unit_per_m_;
  const double error = (p_.error_previous_target ? prev_cmd_ : command) - feedback;
  if (error * limit_state_ <= 0.0) error_i_ += error * ts_;
  const double error_d = (command - prev_cmd_) / ts_ - (feedback - prev_fb_) / ts_;
  prev_cmd_ = command;
  prev_fb_ = feedback;
  double out = p_.bias_V + p_.p * error + p_.i * error_i_ + p_.d * error_d + p_.ff0 * command;
  if (p_.max_output_V != 0.0) {
    if (out > p_.max_output_V) {
      out = p_.max_output_V;
      limit_state_ = 1.0;
    } else if (out < -p_.max_output_V) {
      out = -p_.max_output_V;
      limit_state_ = -1.0;
    } else {
      limit_state_ = 0.0;
    }
  }
  return out + p_.offset_V;  // sum2
}

const std::vector<std::string>& TargetNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = {"pzt"};
    for (const ExportFormatInfo& f : ExportFormats()) n.push_back(f.name);
    return n;
  }();
  return names;
}

namespace {
// The laws a target can run, by the name ExportFormatInfo::target_law gives.
using LawFactory = std::unique_ptr<TargetLaw> (*)(const ExportSpec& spec);
struct LawEntry {
  const char* name;
  LawFactory make;
};
const LawEntry kTargetLaws[] = {
    {"pzt",
     [](const ExportSpec& s) -> std::unique_ptr<TargetLaw> {
       return std::make_unique<PztLaw>(s.design);
     }},
    {"ros2",
     [](const ExportSpec& s) -> std::unique_ptr<TargetLaw> {
       return std::make_unique<Ros2Law>(Ros2ParametersFor(s), ErrorFactor(s),
                                        LengthUnitPerMetre(s.unit),
                                        s.design.discretization.sample_time_s);
     }},
    {"linuxcnc",
     [](const ExportSpec& s) -> std::unique_ptr<TargetLaw> {
       return std::make_unique<LinuxCncLaw>(LinuxCncParametersFor(s), ErrorFactor(s),
                                            LengthUnitPerMetre(s.unit),
                                            s.design.discretization.sample_time_s);
     }},
};

// The law a target runs: "pzt" or a format's target_law.
std::string LawOf(const std::string& target) {
  CheckTargetName(target);
  return target == "pzt" ? target : FindExportFormat(target).target_law;
}
}  // namespace

std::string TargetNamesByLaw(const std::string& before_formats) {
  std::vector<std::string> laws;
  for (const LawEntry& law : kTargetLaws) {
    std::vector<std::string> formats;
    for (const ExportFormatInfo& f : ExportFormats())
      if (f.target_law == law.name && f.name != law.name) formats.push_back(f.name);
    laws.push_back(law.name +
                   (formats.empty() ? "" : " (" + before_formats + JoinNames(formats) + ")"));
  }
  return JoinNames(laws, ", ", " or ");
}

void CheckTargetName(const std::string& name) {
  const auto& n = TargetNames();
  if (std::find(n.begin(), n.end(), name) == n.end())
    throw InvalidArgument("unknown target '" + name + "'; valid: " + JoinNames(n));
}

std::unique_ptr<TargetLaw> MakeTargetLaw(const std::string& target, const ExportSpec& s) {
  const std::string law = LawOf(target);
  for (const LawEntry& entry : kTargetLaws)
    if (law == entry.name) return entry.make(s);
  throw InvalidArgument("export format '" + target + "' names the unregistered target law '" + law +
                        "'");
}
bool BeyondLimits(double command, double lo, double hi) {
  const auto slack = [](double limit) { return 1e-9 * std::max(1.0, std::abs(limit)); };
  return command < lo - slack(lo) || command > hi + slack(hi);
}

SampledController DeployedLaw(const std::string& target, const ExportSpec& spec,
                              bool computation_delay, std::shared_ptr<CommandRecord> record) {
  std::shared_ptr<TargetLaw> law = MakeTargetLaw(target, spec);
  const double lo = spec.design.controller.u_min_V, hi = spec.design.controller.u_max_V;
  auto held = std::make_shared<double>(0.0);
  return [law, lo, hi, computation_delay, record, held](double, double u_ref_V, double y_m) {
    const double command = law->Step(u_ref_V, y_m);
    if (record) {
      record->min_V = std::min(record->min_V, command);
      record->max_V = std::max(record->max_V, command);
      ++record->samples;
      if (BeyondLimits(command, lo, hi)) ++record->beyond_limits;
    }
    const double applied = std::isnan(command) ? command : std::clamp(command, lo, hi);
    if (!computation_delay) return applied;
    const double previous = *held;
    *held = applied;
    return previous;
  };
}

std::vector<std::string> NotCarried(const std::string& target, const ExportSpec& s) {
  std::vector<std::string> out;
  const auto& c = s.design.controller;
  const std::string law = LawOf(target);
  const bool ros2 = law == "ros2", linuxcnc = law == "linuxcnc";
  if (!ros2 && !linuxcnc) return out;
  if (c.UsesFeedforward())
    out.push_back(
        std::string("the hysteresis observer and its feedforward hhat/d: run the c-header "
                    "export's pzt_step(setpoint, measured) beside the PID every Ts and add "
                    "pzt_hysteresis_feedforward_V() to its command") +
        (c.observer_drive == ObserverDrive::kReference
             ? ""
             : " (approximate here: the observer is driven by the applied voltage, which "
               "pzt_step takes to be its own output)") +
        (linuxcnc ? "; or export --format linuxcnc-hybrid, the whole law as one HAL component"
                  : ""));
  if (s.design.gains.kd != 0)
    out.push_back("the derivative filter (Tf = " + render::Num(s.design.derivative_filter_s) +
                  " s): the target differentiates unfiltered, (e_k - e_k-1) / Ts");
  if (c.derivative_on == DerivativeOn::kMeasurement && ros2)
    out.push_back("the derivative on the measurement: pid_controller differentiates the error");
  out.push_back(ros2 ? "the integral rule: forward Euler (backward on humble)"
                     : "the integral rule: rectangular, error_i += e Ts before the output");
  if (ros2 && s.ros_distro == RosDistro::kHumble && c.Saturates())
    out.push_back(
        "the output limits: humble's Pid has no output clamp (only the integral is "
        "clamped), so the total voltage can leave the limits; the amplifier clamps it");
  if (ros2 && c.mode != LoopMode::kPid && c.Saturates()) {
    const Ros2Parameters p = Ros2ParametersFor(s);
    out.push_back("limits for references outside [" + render::Num(p.reference_min_V) + ", " +
                  render::Num(p.reference_max_V) + "] V: the feedforward is added after the clamp");
  }
  if (c.anti_windup == AntiWindup::kBackCalculation && c.Saturates() && c.UsesPid() &&
      (linuxcnc || s.ros_distro == RosDistro::kHumble))
    out.push_back(linuxcnc ? "back-calculation anti-windup: pid.c stops integrating while the "
                             "output sits at a limit (conditional integration)"
                           : "back-calculation anti-windup: humble's Pid only clamps the "
                             "integrated error (antiwindup: true)");
  if (linuxcnc && s.linuxcnc_error_previous_target)
    out.push_back(
        "the error against the current command: error-previous-target compares the "
        "feedback with the previous sample's command (one sample late)");
  return out;
}

}  // namespace pzt

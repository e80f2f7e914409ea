#include "render.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <regex>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "pzt/core/errors.hpp"
#include "pzt/core/observer.hpp"
#include "pzt/core/stage.hpp"
#include "pzt/export/targets.hpp"
#include "pzt/io/parse.hpp"

namespace pzt::render {

using nlohmann::json;

std::string YamlFloat(double v) {
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  if (std::isnan(v)) return ".nan";
  std::string s = Num(v);
  // YAML 1.1 (PyYAML, many tools) reads a float only with a '.': 1e-05 would be a string.
  if (s.find('.') == std::string::npos) {
    const size_t exponent = s.find_first_of("eE");
    s.insert(exponent == std::string::npos ? s.size() : exponent, ".0");
  }
  return s;
}

std::string Marker(const ExportSpec& s, const std::string& format) {
  return "pzt export: " + format + " d_m_per_V=" + Num(s.design.model.d_m_per_V) +
         " error_unit=" + UnitName(s) + " Ts_s=" + Num(s.design.discretization.sample_time_s);
}

namespace {

void EmitYaml(YAML::Emitter& out, const json& j) {
  if (j.is_object()) {
    out << YAML::BeginMap;
    for (auto it = j.begin(); it != j.end(); ++it) {
      out << YAML::Key << it.key() << YAML::Value;
      EmitYaml(out, it.value());
    }
    out << YAML::EndMap;
  } else if (j.is_array()) {
    out << YAML::Flow << YAML::BeginSeq;
    for (const auto& v : j) EmitYaml(out, v);
    out << YAML::EndSeq;
  } else if (j.is_number_float()) {
    out << YAML::Value << YamlFloat(j.get<double>());
  } else if (j.is_number()) {
    out << j.get<long long>();
  } else if (j.is_boolean()) {
    out << j.get<bool>();
  } else if (j.is_null()) {
    out << YAML::Null;
  } else {
    out << YAML::DoubleQuoted << j.get<std::string>();
  }
}

json YamlToJson(const YAML::Node& n) {
  if (n.IsMap()) {
    json j = json::object();
    for (const auto& kv : n) j[kv.first.as<std::string>()] = YamlToJson(kv.second);
    return j;
  }
  if (n.IsSequence()) {
    json j = json::array();
    for (const auto& v : n) j.push_back(YamlToJson(v));
    return j;
  }
  if (n.IsNull()) return nullptr;
  const std::string s = n.as<std::string>();
  if (n.Tag() != "!") {  // plain scalars are typed by the YAML 1.2 core schema
    static const std::regex integer("[-+]?[0-9]+");
    static const std::regex real("[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?");
    // Typed like a YAML loader would, but whole-text strict: an integer beyond 64 bits reads as
    // the real it also is; a real beyond a double stays text, which the typed check then refuses
    // (never an exception from std::stoll, never a silent infinity).
    long long integer_value = 0;
    double real_value = 0.0;
    if (std::regex_match(s, integer) && ParseInteger(s, &integer_value).empty())
      return integer_value;
    if (std::regex_match(s, real) && ParseDouble(s, &real_value).empty()) return real_value;
    if (s == ".inf" || s == "+.inf") return std::numeric_limits<double>::infinity();
    if (s == "-.inf") return -std::numeric_limits<double>::infinity();
    if (s == "true" || s == "false") return s == "true";
    if (s == "null" || s == "~") return nullptr;
  }
  return s;
}

}  // namespace

std::string Yaml(const json& doc) {
  YAML::Emitter out;
  out << YAML::Comment("pzt export: yaml (the json format's content)");
  out << YAML::Newline;
  EmitYaml(out, doc);
  return std::string(out.c_str()) + "\n";
}

json ParseYaml(const std::string& text, const std::string& path) {
  try {
    return YamlToJson(YAML::Load(text));
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line + 1, "", std::string("invalid YAML: ") + e.msg);
  }
}

std::string Ros2(const ExportSpec& s) {
  const auto& d = s.design;
  const std::string u = UnitName(s);
  const Ros2Parameters p = Ros2ParametersFor(s);
  const std::string distro = RosDistroName(p.distro);
  const bool humble = p.distro == RosDistro::kHumble;
  const double ts = d.discretization.sample_time_s;
  const long rate_Hz = std::lround(1.0 / ts);
  const double f = ErrorFactor(s);
  std::ostringstream o;
  o << "# " << Marker(s, "ros2") << " ros_distro=" << distro << "\n"
    << "# ros2_control pid_controller (ros2_controllers " << distro
    << ", control_toolbox Pid) parameters from " << s.source << ".\n"
    << "# Error, reference and state in " << u << ", command in V: p [V/" << u << "], i [V/(" << u
    << " s)], d [V s/" << u << "],\n"
    << "# clamps [V], feedforward_gain [V/" << u << "] times the reference (u_ref = r/d).\n"
    << "# What runs (" << distro
    << "): u = feedforward_gain r + pid, pid = p e + i_term + d (e_k - "
       "e_k-1)/Ts"
    << (humble ? ", i_term = clamp(i sum e Ts, i_clamp)"
               : ", clamped to [u_clamp_min, u_clamp_max]")
    << ".\n";
  if (d.controller.Saturates()) {
    if (p.total_within_limits)
      o << "# The clamps leave room for the feedforward: the total stays inside ["
        << Num(d.controller.u_min_V) << ", " << Num(d.controller.u_max_V)
        << "] V for references from " << Num(p.reference_min_V * f) << " to "
        << Num(p.reference_max_V * f) << " " << u << ".\n";
    else
      o << "# These parameters CANNOT keep the total voltage inside the limits ["
        << Num(d.controller.u_min_V) << ", " << Num(d.controller.u_max_V) << "] V"
        << (humble ? ": humble's Pid has no output clamp" : "") << "; the amplifier must.\n";
  }
  if (humble && p.feedforward_gain != 0)
    o << "# humble applies feedforward_gain only after: ros2 service call "
         "/pid_controller/set_feedforward_control std_srvs/srv/SetBool \"{data: true}\"\n";
  for (const auto& n : NotCarried("ros2", s)) o << "# Not carried: " << n << ".\n";
  if (std::abs(rate_Hz * ts - 1.0) > 1e-9)
    o << "# update_rate is an integer [Hz]: " << rate_Hz << " Hz is not exactly 1/Ts.\n";
  o << "controller_manager:\n"
    << "  ros__parameters:\n"
    << "    update_rate: " << rate_Hz << "  # Hz, 1/Ts\n"
    << "    pid_controller:\n"
    << "      type: pid_controller/PidController\n"
    << "\n"
    << "pid_controller:\n"
    << "  ros__parameters:\n"
    << "    dof_names: [" << s.dof << "]\n"
    << "    command_interface: \"effort\"  # your hardware's voltage command interface\n"
    << "    reference_and_state_interfaces: [\"position\"]  # displacement in " << u << "\n";
  if (p.distro == RosDistro::kJazzy)
    o << "    enable_feedforward: " << (p.feedforward_gain != 0 ? "true" : "false") << "\n";
  o << "    gains:\n"
    << "      " << s.dof << ":\n"
    << "        p: " << YamlFloat(p.p) << "\n"
    << "        i: " << YamlFloat(p.i) << "\n"
    << "        d: " << YamlFloat(p.d) << "\n";
  if (!humble)
    o << "        u_clamp_max: " << YamlFloat(p.u_clamp_max) << "\n"
      << "        u_clamp_min: " << YamlFloat(p.u_clamp_min) << "\n";
  o << "        i_clamp_max: " << YamlFloat(p.i_clamp_max) << "\n"
    << "        i_clamp_min: " << YamlFloat(p.i_clamp_min) << "\n";
  if (humble) {
    o << "        antiwindup: " << (p.antiwindup ? "true" : "false") << "\n";
  } else {
    o << "        antiwindup_strategy: \"" << p.antiwindup_strategy << "\"\n"
      << "        tracking_time_constant: " << YamlFloat(p.tracking_time_constant_s) << "\n"
      << "        error_deadband: 0.0\n";
  }
  o << "        feedforward_gain: " << YamlFloat(p.feedforward_gain) << "\n";
  return o.str();
}

std::string LinuxCnc(const ExportSpec& s) {
  const auto& d = s.design;
  const std::string u = UnitName(s);
  const LinuxCncParameters p = LinuxCncParametersFor(s);
  const long period_ns = std::lround(d.discretization.sample_time_s * 1e9);
  std::ostringstream o;
  o << "# " << Marker(s, "linuxcnc") << "\n"
    << "# LinuxCNC pid component (hal/components/pid.c) gains from " << s.source
    << "; machine unit " << u << ", output in V.\n"
    << "# P [V/" << u << "], I [V/(" << u << " s)], D [V s/" << u << "], FF0 [V/" << u
    << "] (u_ref = command / d), BIAS, MAX_OUTPUT, OFFSET [V].\n"
    << "# What runs: e = " << (p.error_previous_target ? "previous command" : "command")
    << " - feedback; error_i += e Ts unless the output\n"
    << "# sat at a limit in e's direction; out = BIAS + P e + I error_i + D ((cmd - cmd_prev) -\n"
    << "# (fb - fb_prev)) / Ts + FF0 cmd, clamped to +-MAX_OUTPUT (0 = no limit); then sum2 adds "
       "OFFSET.\n";
  if (p.offset_V != 0.0)
    o << "# The limits [" << Num(d.controller.u_min_V) << ", " << Num(d.controller.u_max_V)
      << "] V are asymmetric and maxoutput is symmetric: pid clamps to +-" << Num(p.max_output_V)
      << " V\n# around BIAS = -OFFSET and sum2 adds OFFSET back, so the output is clamped to the "
         "limits and\n# pid's anti-windup acts at both of them.\n";
  for (const auto& n : NotCarried("linuxcnc", s)) o << "# Not carried: " << n << ".\n";
  o << "# HAL (the servo thread period must be SERVO_PERIOD). pid loads once per configuration: a\n"
    << "# second 'loadrt pid' fails ('pid: already exists'). So, if your HAL loads no pid yet:\n"
    << "#   loadrt pid names=pzt-pid\n"
    << "# If it does, add the channel to that line instead: append ,pzt-pid to its names=, or\n"
    << "# replace num_chan=N by names=pid.0,...,pid.N-1,pzt-pid (the existing channels keep\n"
    << "# their names pid.0 ... pid.N-1). Then:\n";
  if (p.offset_V != 0.0) o << "#   loadrt sum2 names=pzt-offset\n";
  o << "#   addf pzt-pid.do-pid-calcs servo-thread\n";
  if (p.offset_V != 0.0) o << "#   addf pzt-offset servo-thread\n";
  for (const char* pin : {"Pgain P", "Igain I", "Dgain D", "FF0 FF0", "FF1 FF1", "FF2 FF2",
                          "bias BIAS", "deadband DEADBAND", "maxoutput MAX_OUTPUT",
                          "maxerror MAX_ERROR", "maxerrorI MAX_ERROR_I", "maxerrorD MAX_ERROR_D"}) {
    const std::string t = pin;
    const size_t sp = t.find(' ');
    o << "#   setp pzt-pid." << t.substr(0, sp) << " [PZT_PID]" << t.substr(sp + 1) << "\n";
  }
  o << "#   setp pzt-pid.error-previous-target " << (p.error_previous_target ? "true" : "false")
    << "\n"
    << "#   net pzt-command <your setpoint in " << u << "> => pzt-pid.command\n"
    << "#   net pzt-feedback <your displacement sensor in " << u << "> => pzt-pid.feedback\n"
    << "#   net pzt-enable <your enable signal> => pzt-pid.enable\n";
  if (p.offset_V != 0.0)
    o << "#   setp pzt-offset.offset [PZT_PID]OFFSET\n"
      << "#   net pzt-pid-out pzt-pid.output => pzt-offset.in0\n"
      << "#   net pzt-voltage pzt-offset.out => <your amplifier input, V>\n";
  else
    o << "#   net pzt-voltage pzt-pid.output => <your amplifier input, V>\n";
  o << "[PZT_PID]\n"
    << "P = " << Num(p.p) << "\n"
    << "I = " << Num(p.i) << "\n"
    << "D = " << Num(p.d) << "\n"
    << "FF0 = " << Num(p.ff0) << "\n"
    << "FF1 = 0.0\nFF2 = 0.0\n"
    << "BIAS = " << Num(p.bias_V) << "\n"
    << "DEADBAND = 0.0\n"
    << "MAX_OUTPUT = " << Num(p.max_output_V) << "\n"
    << "MAX_ERROR = 0.0\nMAX_ERROR_I = 0.0\nMAX_ERROR_D = 0.0\n"
    << "OFFSET = " << Num(p.offset_V) << "\n"
    << "SERVO_PERIOD = " << period_ns << "\n";
  return o.str();
}

std::string Matlab(const ExportSpec& s) {
  const auto& d = s.design;
  const double f = ErrorFactor(s);
  const std::string u = UnitName(s);
  auto mat = [](const Eigen::Matrix3d& m) {
    std::string out = "[";
    for (int r = 0; r < 3; ++r)
      out += Num(m(r, 0)) + " " + Num(m(r, 1)) + " " + Num(m(r, 2)) + (r < 2 ? "; " : "]");
    return out;
  };
  auto col = [](const Eigen::Vector3d& v) {
    return "[" + Num(v[0]) + "; " + Num(v[1]) + "; " + Num(v[2]) + "]";
  };
  const bool on_error = d.controller.derivative_on == DerivativeOn::kError;
  const std::string iformula = DiscreteMethodName(d.discretization.integral_method);
  const std::string dformula = DiscreteMethodName(d.discretization.derivative_method);
  std::ostringstream o;
  o << "% " << Marker(s, "matlab") << "\n"
    << "% Discrete hybrid controller from " << s.source << ". Error in " << u << ", output in V.\n"
    << "% Runs unmodified in MATLAB (Control System Toolbox) and GNU Octave (control package).\n"
    << "if exist('OCTAVE_VERSION', 'builtin'), pkg load control; end\n"
    << "d = " << Num(d.model.d_m_per_V) << ";  % m/V, the d used for the unit conversion\n"
    << "Ts = " << Num(d.discretization.sample_time_s) << ";  % s\n"
    << "Kp = " << Num(d.gains.kp / f) << ";  % V/" << u << "\n"
    << "Ki = " << Num(d.gains.ki / f) << ";  % V/(" << u << " s)\n"
    << "Kd = " << Num(d.gains.kd / f) << ";  % V s/" << u << "\n"
    << "Tf = " << Num(d.derivative_filter_s) << ";  % s, derivative filter\n"
    << "% The discrete PID pzt runs (IFormula " << iformula << ", DFormula " << dformula
    << "), built as explicit\n"
    << "% transfer functions in z so that MATLAB and Octave give the same numbers (Octave's\n"
    << "% pid() knows no IFormula/DFormula and puts continuous coefficients into z):\n"
    << "%   u_pid = C_pi e + C_d s, s = " << (on_error ? "e" : "-y (derivative on the measurement)")
    << "\n"
    << "% From zero states C equals pzt's controller whenever the error is zero at the first\n"
    << "% sample (a stage at rest); pzt starts its states at the first error instead (no kick).\n"
    << "kp_z = " << Num(d.pid.kp / f) << ";\n"
    << "C_pi = kp_z + tf([" << Num(d.pid.i_c0 / f) << " " << Num(d.pid.i_c1 / f)
    << "], [1 -1], Ts);  % V/" << u << "\n"
    << "C_d = tf([" << Num(d.pid.d_b0 / f) << " " << Num(d.pid.d_b1 / f) << "], [1 "
    << Num(-d.pid.d_a1) << "], Ts);  % V/" << u << "\n";
  if (on_error)
    o << "C = C_pi + C_d;  % u_pid = C e\n";
  else
    o << "% Derivative on the measurement: u_pid = C_pi e - C_d y; C below is the error-only "
         "part.\nC = C_pi;\n";
  o << "if ~exist('OCTAVE_VERSION', 'builtin')\n"
    << "  % The same controller as MATLAB's pid object (identical coefficients):\n"
    << "  C_pid = pid(Kp, Ki, Kd, Tf, Ts, 'IFormula', '" << iformula << "', 'DFormula', '"
    << dformula << "');\n"
    << "end\n"
    << "u_limits = [" << Num(d.controller.u_min_V) << " " << Num(d.controller.u_max_V)
    << "];  % V, the total command is clamped here\n"
    << "anti_windup = '" << AntiWindupName(d.controller.anti_windup)
    << "';  % none, clamping or back-calculation\n"
    << "Tt = " << Num(d.tracking_time_s) << ";  % s, back-calculation tracking time (0: unused)\n"
    << "aw_gain = " << Num(d.back_calculation_gain) << ";  % 1 - exp(-Ts/Tt) (0: unused)\n"
    << "% The discrete PID's coefficients on the error in " << u
    << " (output V), as pzt runs them:\n"
    << "pid_z = struct('kp', " << Num(d.pid.kp / f) << ", 'i_c0', " << Num(d.pid.i_c0 / f)
    << ", 'i_c1', " << Num(d.pid.i_c1 / f) << ", 'd_a1', " << Num(d.pid.d_a1) << ", 'd_b0', "
    << Num(d.pid.d_b0 / f) << ", 'd_b1', " << Num(d.pid.d_b1 / f) << ");\n"
    << "% The law pzt runs every Ts (r, y in " << u
    << "; e = r - y; s = " << (on_error ? "e" : "-y") << "; I, D in V):\n"
    << "%   first sample: e_prev = e, s_prev = s, I = D = 0 (no update); later samples:\n"
    << "%   I = I + pid_z.i_c0 e + pid_z.i_c1 e_prev;  D = pid_z.d_a1 D + pid_z.d_b0 s + "
       "pid_z.d_b1 s_prev\n"
    << "%   u_cmd = " << (d.controller.mode == LoopMode::kPid ? "" : "r / (d * unit_per_m) + ")
    << (d.controller.UsesFeedforward() ? "hhat / d + " : "") << "pid_z.kp e + I + D;  "
    << "u = min(max(u_cmd, u_limits(1)), u_limits(2))\n"
    << "%   anti-windup (only when u ~= u_cmd): "
    << (d.controller.anti_windup == AntiWindup::kClamping
            ? "clamping: if (u_cmd > u_limits(2) && e > 0) || (u_cmd < u_limits(1) && e < 0),\n"
              "%   undo this sample's I step"
        : d.controller.anti_windup == AntiWindup::kBackCalculation
            ? "back-calculation: I = I + aw_gain * (u - u_cmd), after the output"
            : "none")
    << "\n%   then e_prev = e, s_prev = s.\n"
    << "unit_per_m = " << Num(LengthUnitPerMetre(s.unit)) << ";  % " << u << " per m\n"
    << "% Hysteresis observer, state [xhat (m); vhat (m/s); hhat (m)], input u_obs (V, the "
    << ObserverDriveName(d.controller.observer_drive) << "), output y (m)\n"
    << "A = " << mat(StageStateMatrix(d.model)) << ";\n"
    << "B = " << col(StageInputVector(d.model)) << ";\n"
    << "C_obs = [1 0 0];\n"
    << "L = " << col(d.observer_gain) << ";\n"
    << "% Exact zero-order-hold discretisation of the linear part (hhat jumps with u_obs by the\n"
    << "% exact Bouc-Wen update at each sample):\n"
    << "Phi = " << mat(d.observer.phi) << ";\n"
    << "Gamma_u = " << col(d.observer.gamma_u) << ";\n"
    << "Gamma_y = " << col(d.observer.gamma_y) << ";\n"
    << "bouc_wen = struct('alpha_d', " << Num(d.observer.hysteresis.gain_m_per_V) << ", 'beta', "
    << Num(d.observer.hysteresis.beta_per_V) << ", 'gamma', "
    << Num(d.observer.hysteresis.gamma_per_V) << ");  % m/V, 1/V, 1/V\n"
    << "% Feedforward: u = " << (d.controller.mode == LoopMode::kPid ? "" : "u_ref + ")
    << (d.controller.UsesFeedforward() ? "hhat / d + " : "") << "u_pid, u_ref = r / d (r in m)\n";
  // The stage linearised at rest (h = 0, where dh/du = alpha d on the first branch): x'' =
  // k/m (d (1 - alpha) u - x) - b/m x'.
  const StageParams& m = d.model;
  const StageMotion<double> motion(m);
  o << "% The stage (the model above) linearised at rest, where the hysteresis grows as alpha d "
       "u:\n"
    << "% x'' = k/m (d (1 - alpha) u - x) - b/m x', u in V, output in " << u << ".\n"
    << "% G_c is continuous; G its zero-order hold at Ts, so that margin(C * G), feedback(C * G, "
       "1)\n"
    << "% and step(feedback(C * G, 1)) work on the discrete PID above.\n"
    << "A_plant = [0 1; " << Num(-motion.k_over_m) << " " << Num(-motion.b_over_m) << "];\n"
    << "B_plant = [0; " << Num(motion.k_over_m * m.d_m_per_V * (1 - m.alpha)) << "];\n"
    << "G_c = ss(A_plant, B_plant, [" << Num(LengthUnitPerMetre(s.unit)) << " 0], 0);  % V -> " << u
    << "\n"
    << "G = c2d(G_c, Ts, 'zoh');\n";
  return o.str();
}

}  // namespace pzt::render

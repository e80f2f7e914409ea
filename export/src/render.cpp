#include "render.hpp"

#include <cmath>
#include <cstdio>
#include <regex>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "pzt/core/errors.hpp"
#include "pzt/core/observer.hpp"

namespace pzt::render {

using nlohmann::json;

std::string Num(double v) {
  if (std::isinf(v)) return v > 0 ? "1e308" : "-1e308";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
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
    out << YAML::Value << Num(j.get<double>());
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
  if (n.Tag() != "!") {  // plain scalars may be numbers; quoted ones stay strings
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (!s.empty() && end == s.c_str() + s.size()) return v;
    if (s == "true" || s == "false") return s == "true";
  }
  return s;
}

const char* AntiWindupRos(AntiWindup a) {
  switch (a) {
    case AntiWindup::kNone:
      return "none";
    case AntiWindup::kClamping:
      return "conditional_integration";
    case AntiWindup::kBackCalculation:
      return "back_calculation";
  }
  return "none";
}

double RegexNumber(const std::string& text, const std::string& pattern, const std::string& path,
                   const std::string& field) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(pattern))) throw InputError(path, 0, field, "missing");
  char* end = nullptr;
  const std::string s = m[1].str();
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v))
    throw InputError(path, 0, field, "'" + s + "' is not a finite number");
  return v;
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
  const double f = ErrorFactor(s);
  const std::string u = UnitName(s);
  std::ostringstream o;
  o << "# " << Marker(s, "ros2") << "\n"
    << "# ros2_control pid_controller (control_toolbox) gains from " << s.source << ".\n"
    << "# Error and measurement in " << u << ", command in V: p [V/" << u << "], i [V/(" << u
    << " s)], d [V s/" << u << "];\n"
    << "# clamps in V. feedforward_gain [V/" << u << "] multiplies the reference (u_ref = r/d).\n"
    << "# Not representable here, and to be run beside it: the hysteresis observer and its\n"
    << "# feedforward hhat/d (see the json or c-header export).\n"
    << "pid_controller:\n"
    << "  ros__parameters:\n"
    << "    dof_names: [" << s.dof << "]\n"
    << "    gains:\n"
    << "      " << s.dof << ":\n"
    << "        p: " << Num(d.gains.kp / f) << "\n"
    << "        i: " << Num(d.gains.ki / f) << "\n"
    << "        d: " << Num(d.gains.kd / f) << "\n"
    << "        i_clamp_max: " << Num(d.controller.u_max_V) << "\n"
    << "        i_clamp_min: " << Num(d.controller.u_min_V) << "\n"
    << "        u_clamp_max: " << Num(d.controller.u_max_V) << "\n"
    << "        u_clamp_min: " << Num(d.controller.u_min_V) << "\n"
    << "        antiwindup_strategy: \"" << AntiWindupRos(d.controller.anti_windup) << "\"\n"
    << "        feedforward_gain: " << Num(d.controller.mode == LoopMode::kPid ? 0.0 : 1.0 / f)
    << "\n"
    << "        error_deadband: 0.0\n";
  return o.str();
}

std::string LinuxCnc(const ExportSpec& s) {
  const auto& d = s.design;
  const double f = ErrorFactor(s);
  const std::string u = UnitName(s);
  const double max_output =
      std::isfinite(d.controller.u_max_V) && std::isfinite(d.controller.u_min_V)
          ? std::max(std::abs(d.controller.u_max_V), std::abs(d.controller.u_min_V))
          : 0.0;
  std::ostringstream o;
  o << "# " << Marker(s, "linuxcnc") << "\n"
    << "# LinuxCNC pid component gains from " << s.source << "; error in " << u
    << ", output in V.\n"
    << "# P [V/" << u << "], I [V/(" << u << " s)], D [V s/" << u << "], FF0 [V/" << u
    << "] (u_ref = command / d), MAX_OUTPUT [V] (0 = no limit).\n"
    << "# The pid component samples at the servo thread period; design Ts = "
    << Num(d.discretization.sample_time_s) << " s.\n"
    << "# Not representable here: the hysteresis observer and its feedforward hhat/d.\n"
    << "# HAL: setp pid.0.Pgain [PZT_PID]P, setp pid.0.Igain [PZT_PID]I, setp pid.0.Dgain "
       "[PZT_PID]D,\n"
    << "#      setp pid.0.FF0 [PZT_PID]FF0, setp pid.0.maxoutput [PZT_PID]MAX_OUTPUT, ...\n"
    << "[PZT_PID]\n"
    << "P = " << Num(d.gains.kp / f) << "\n"
    << "I = " << Num(d.gains.ki / f) << "\n"
    << "D = " << Num(d.gains.kd / f) << "\n"
    << "FF0 = " << Num(d.controller.mode == LoopMode::kPid ? 0.0 : 1.0 / f) << "\n"
    << "FF1 = 0.0\nFF2 = 0.0\nBIAS = 0.0\nDEADBAND = 0.0\n"
    << "MAX_OUTPUT = " << Num(max_output) << "\n"
    << "MAX_ERROR = 0.0\nMAX_ERROR_I = 0.0\nMAX_ERROR_D = 0.0\n";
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
  std::ostringstream o;
  o << "% " << Marker(s, "matlab") << "\n"
    << "% Discrete hybrid controller from " << s.source << ". Error in " << u << ", output in V.\n"
    << "d = " << Num(d.model.d_m_per_V) << ";  % m/V, the d used for the unit conversion\n"
    << "Ts = " << Num(d.discretization.sample_time_s) << ";  % s\n"
    << "Kp = " << Num(d.gains.kp / f) << ";  % V/" << u << "\n"
    << "Ki = " << Num(d.gains.ki / f) << ";  % V/(" << u << " s)\n"
    << "Kd = " << Num(d.gains.kd / f) << ";  % V s/" << u << "\n"
    << "Tf = " << Num(d.derivative_filter_s) << ";  % s, derivative filter\n"
    << "C = pid(Kp, Ki, Kd, Tf, Ts);\n"
    << "C.IFormula = '" << DiscreteMethodName(d.discretization.integral_method) << "';\n"
    << "C.DFormula = '" << DiscreteMethodName(d.discretization.derivative_method) << "';\n"
    << "u_limits = [" << Num(d.controller.u_min_V) << " " << Num(d.controller.u_max_V)
    << "];  % V\n"
    << "% Hysteresis observer, state [xhat (m); vhat (m/s); hhat (m)], input u_obs (V, the "
    << ObserverDriveName(d.controller.observer_drive) << "), output y (m)\n"
    << "A = " << mat(StageStateMatrix(d.model)) << ";\n"
    << "B = [0; " << Num(d.model.k_N_per_m * d.model.d_m_per_V / d.model.m_kg) << "; 0];\n"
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
    << "% Feedforward: u = u_ref + hhat / d + C(e), u_ref = r / d (r in m)\n";
  return o.str();
}

ReadBack ReadMarkers(const std::string& text, const std::string& path, ExportFormat format) {
  ReadBack r;
  r.format = format;
  const std::string num = "([-+0-9.eEinf]+)";
  r.d_m_per_V = RegexNumber(text, "d_m_per_V=" + num, path, "d_m_per_V");
  r.sample_time_s = RegexNumber(text, "Ts_s=" + num, path, "Ts_s");
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("error_unit=(m|um)")))
    throw InputError(path, 1, "error_unit", "missing from the 'pzt export:' line");
  const double f = r.d_m_per_V * (m[1] == "um" ? 1e6 : 1.0);
  double kp = 0, ki = 0, kd = 0;
  switch (format) {
    case ExportFormat::kRos2: {
      const json doc = ParseYaml(text, path);
      try {
        const json& params = doc.at("pid_controller").at("ros__parameters");
        const json& g = params.at("gains").at(params.at("dof_names").at(0).get<std::string>());
        kp = g.at("p").get<double>();
        ki = g.at("i").get<double>();
        kd = g.at("d").get<double>();
      } catch (const json::exception& e) {
        throw InputError(path, 0, "pid_controller.ros__parameters.gains",
                         std::string("missing or not a number: ") + e.what());
      }
      break;
    }
    case ExportFormat::kLinuxCnc:
      kp = RegexNumber(text, "\\nP = " + num, path, "P");
      ki = RegexNumber(text, "\\nI = " + num, path, "I");
      kd = RegexNumber(text, "\\nD = " + num, path, "D");
      break;
    case ExportFormat::kMatlab:
      kp = RegexNumber(text, "\\nKp = " + num + ";", path, "Kp");
      ki = RegexNumber(text, "\\nKi = " + num + ";", path, "Ki");
      kd = RegexNumber(text, "\\nKd = " + num + ";", path, "Kd");
      break;
    case ExportFormat::kCHeader:
      kp = RegexNumber(text, "#define PZT_KP \\(" + num + "\\)", path, "PZT_KP");
      ki = RegexNumber(text, "#define PZT_KI \\(" + num + "\\)", path, "PZT_KI");
      kd = RegexNumber(text, "#define PZT_KD \\(" + num + "\\)", path, "PZT_KD");
      break;
    default:
      throw InvalidArgument("ReadMarkers: not a marker format");
  }
  r.gains_V = {kp * f, ki * f, kd * f};
  return r;
}

}  // namespace pzt::render

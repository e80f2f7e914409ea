// The readers behind ReadExportFile, one per format: the gains, limits, anti-windup and
// derivative filter from the format's own fields; d, the unit and Ts from the "pzt export:"
// marker of the non-JSON formats.

#include <cmath>
#include <limits>
#include <regex>

#include "pzt/core/errors.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/parse.hpp"
#include "render.hpp"

namespace pzt::render {

using nlohmann::json;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double ParseField(const std::string& value, const std::string& path, const std::string& field) {
  if (value == "HUGE_VAL") return kInf;
  if (value == "-HUGE_VAL") return -kInf;
  double v = 0.0;
  const std::string problem = ParseDouble(value, &v);
  if (!problem.empty()) throw InputError(path, 0, field, problem);
  return std::abs(v) >= 1e308 ? std::copysign(kInf, v) : v;  // Num writes +-1e308 for none
}

}  // namespace

double RegexNumber(const std::string& text, const std::string& pattern, const std::string& path,
                   const std::string& field) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(pattern))) throw InputError(path, 0, field, "missing");
  return ParseField(m[1].str(), path, field);
}

std::string RegexText(const std::string& text, const std::string& pattern, const std::string& path,
                      const std::string& field) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(pattern))) throw InputError(path, 0, field, "missing");
  return m[1].str();
}

// d, Ts and the unit factor f (e_unit = f e_V) of the marker line.
ReadBack FromMarker(const std::string& text, const std::string& path, double* f) {
  ReadBack r;
  r.d_m_per_V = RegexNumber(text, "d_m_per_V=" + kNumber, path, "d_m_per_V");
  r.sample_time_s = RegexNumber(text, "Ts_s=" + kNumber, path, "Ts_s");
  std::smatch m;
  if (!std::regex_search(text, m,
                         std::regex("error_unit=(" + JoinNames(kLengthUnitNames, "|") + ")\\b")))
    throw InputError(path, 1, "error_unit", "missing from the 'pzt export:' line");
  *f = r.d_m_per_V * LengthUnitPerMetre(ParseLengthUnit(m[1]));
  return r;
}

namespace {

json LimitOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double NullIsNone(const json& j, double none) { return j.is_null() ? none : j.get<double>(); }

}  // namespace

ReadBack ReadDocument(const json& doc, const std::string& path) {
  ReadBack r;
  if (!doc.contains("gains_on_error_in_V"))
    throw InputError(path, 0, "gains_on_error_in_V", "missing");
  r.gains_V = GainsFromJson(doc["gains_on_error_in_V"], path);
  r.d_m_per_V = RequireNumber(doc, "d_m_per_V", path);
  r.sample_time_s = RequireNumber(doc, "sample_time_s", path);
  try {
    const json& limits = doc.at("limits");
    r.u_min_V = NullIsNone(limits.at("u_min_V"), -kInf);
    r.u_max_V = NullIsNone(limits.at("u_max_V"), kInf);
    r.anti_windup = limits.at("anti_windup").get<std::string>();
    r.derivative_filter_s = doc.at("discretization").at("Tf_s").get<double>();
  } catch (const json::exception& e) {
    throw InputError(path, 0, "limits / discretization.Tf_s",
                     std::string("missing or of the wrong type: ") + e.what());
  }
  return r;
}

ReadBack ReadRos2(const std::string& text, const std::string& path) {
  double f = 0;
  ReadBack r = FromMarker(text, path, &f);
  const json doc = ParseYaml(text, path);
  try {
    const json& params = doc.at("pid_controller").at("ros__parameters");
    const json& g = params.at("gains").at(params.at("dof_names").at(0).get<std::string>());
    r.gains_V = {g.at("p").get<double>() * f, g.at("i").get<double>() * f,
                 g.at("d").get<double>() * f};
    if (g.contains("antiwindup_strategy")) {
      const std::string strategy = g["antiwindup_strategy"].get<std::string>();
      r.anti_windup = strategy == "conditional_integration" ? "clamping"
                      : strategy == "back_calculation"      ? "back-calculation"
                                                            : strategy;
      r.pid_clamp_V = {g.at("u_clamp_min").get<double>(), g.at("u_clamp_max").get<double>()};
    } else {
      r.anti_windup = g.at("antiwindup").get<bool>() ? "clamping" : "none";
      r.pid_clamp_V = {-kInf, kInf};
    }
  } catch (const json::exception& e) {
    throw InputError(path, 0, "pid_controller.ros__parameters.gains",
                     std::string("missing or not a number: ") + e.what());
  }
  r.derivative_filter_s = 0.0;  // pid_controller differentiates unfiltered
  return r;
}

ReadBack ReadLinuxCnc(const std::string& text, const std::string& path) {
  double f = 0;
  ReadBack r = FromMarker(text, path, &f);
  const std::string n = "\\n";
  r.gains_V = {RegexNumber(text, n + "P = " + kNumber, path, "P") * f,
               RegexNumber(text, n + "I = " + kNumber, path, "I") * f,
               RegexNumber(text, n + "D = " + kNumber, path, "D") * f};
  const double max_output = RegexNumber(text, n + "MAX_OUTPUT = " + kNumber, path, "MAX_OUTPUT");
  const double offset = RegexNumber(text, n + "OFFSET = " + kNumber, path, "OFFSET");
  r.u_min_V = max_output == 0 ? -kInf : offset - max_output;
  r.u_max_V = max_output == 0 ? kInf : offset + max_output;
  r.anti_windup = max_output == 0 ? "none" : "clamping";  // pid.c: no integration at a limit
  r.derivative_filter_s = 0.0;
  return r;
}

ReadBack ReadMatlab(const std::string& text, const std::string& path) {
  double f = 0;
  ReadBack r = FromMarker(text, path, &f);
  r.gains_V = {RegexNumber(text, "\\nKp = " + kNumber + ";", path, "Kp") * f,
               RegexNumber(text, "\\nKi = " + kNumber + ";", path, "Ki") * f,
               RegexNumber(text, "\\nKd = " + kNumber + ";", path, "Kd") * f};
  r.u_min_V = RegexNumber(text, "\\nu_limits = \\[" + kNumber + " ", path, "u_limits");
  r.u_max_V = RegexNumber(text, "\\nu_limits = \\[\\S+ " + kNumber + "\\]", path, "u_limits");
  r.anti_windup = RegexText(text, "\\nanti_windup = '([a-z-]+)'", path, "anti_windup");
  r.derivative_filter_s = RegexNumber(text, "\\nTf = " + kNumber + ";", path, "Tf");
  return r;
}

ReadBack ReadCHeader(const std::string& text, const std::string& path) {
  double f = 0;
  ReadBack r = FromMarker(text, path, &f);
  auto define = [&](const std::string& name) {
    return RegexNumber(text, "#define " + name + " \\(" + kNumber + "\\)", path, name);
  };
  r.gains_V = {define("PZT_KP") * f, define("PZT_KI") * f, define("PZT_KD") * f};
  r.u_min_V = define("PZT_U_MIN_V");
  r.u_max_V = define("PZT_U_MAX_V");
  r.derivative_filter_s = define("PZT_TF_S");
  const double aw =
      RegexNumber(text, "const int anti_windup = " + kNumber + ";", path, "anti_windup");
  r.anti_windup = aw == 1 ? "clamping" : (aw == 2 ? "back-calculation" : "none");
  return r;
}

ReadBack ReadPython(const std::string& text, const std::string& path) {
  double f = 0;
  ReadBack r = FromMarker(text, path, &f);
  r.gains_V = {RegexNumber(text, "\\nKp = " + kNumber, path, "Kp") * f,
               RegexNumber(text, "\\nKi = " + kNumber, path, "Ki") * f,
               RegexNumber(text, "\\nKd = " + kNumber, path, "Kd") * f};
  r.u_min_V = RegexNumber(text, "\\nu_limits = \\(" + kNumber + ",", path, "u_limits");
  r.u_max_V = RegexNumber(text, "\\nu_limits = \\(\\S+ " + kNumber + "\\)", path, "u_limits");
  r.anti_windup = RegexText(text, "\\nanti_windup = \"([a-z-]+)\"", path, "anti_windup");
  r.derivative_filter_s = RegexNumber(text, "\\nTf = " + kNumber, path, "Tf");
  return r;
}

json ReadBackToJson(const ReadBack& r) {
  json j = {{"gains_on_error_in_V", GainsToJson(r.gains_V)},
            {"d_m_per_V", r.d_m_per_V},
            {"sample_time_s", r.sample_time_s},
            {"anti_windup", r.anti_windup},
            {"derivative_filter_s", r.derivative_filter_s}};
  if (std::isnan(r.u_min_V))
    j["limits_V"] = "not in the file: it clamps the PID, the feedforward is added after";
  else
    j["limits_V"] = {LimitOrNull(r.u_min_V), LimitOrNull(r.u_max_V)};
  if (!std::isnan(r.pid_clamp_V.first))
    j["pid_clamp_V"] = {LimitOrNull(r.pid_clamp_V.first), LimitOrNull(r.pid_clamp_V.second)};
  return j;
}

}  // namespace pzt::render

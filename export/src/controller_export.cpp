#include "pzt/export/controller_export.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/core/named_values.hpp"
#include "pzt/io/json_io.hpp"

namespace pzt {

using nlohmann::json;

double ErrorFactor(const ExportSpec& s) {
  return LengthUnitPerMetre(s.unit) * s.design.model.d_m_per_V;
}
std::string UnitName(const ExportSpec& s) { return LengthUnitName(s.unit); }

std::string AntiWindupLaw(const DiscreteControllerDesign& d) {
  switch (d.controller.anti_windup) {
    case AntiWindup::kNone:
      return "none: I_k integrates whatever the output";
    case AntiWindup::kClamping:
      return "clamping (conditional integration): I_k = I_k-1 when u_cmd is beyond a limit and "
             "e_k pushes further into it";
    case AntiWindup::kBackCalculation:
      return "back-calculation: after the output, I_k += back_calculation_gain (u_k - u_cmd), "
             "back_calculation_gain = 1 - exp(-Ts / tracking_time_s)";
  }
  return "";
}

json ExportDocument(const ExportSpec& s) {
  const auto& d = s.design;
  const double f = ErrorFactor(s);
  const std::string u = UnitName(s);
  auto matrix = [](const Eigen::Matrix3d& m) {
    json rows = json::array();
    for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
    return rows;
  };
  auto vec = [](const Eigen::Vector3d& v) { return json{v[0], v[1], v[2]}; };
  const auto limit = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json doc;
  doc["format"] = "pzt-controller";
  doc["version"] = 1;
  doc["model"] = "piezo-stage";
  doc["source"] = s.source;
  doc["error_unit"] = u;
  doc["d_m_per_V"] = d.model.d_m_per_V;
  doc["gains_on_error_in_V"] = {{"Kp", d.gains.kp},
                                {"Ki", d.gains.ki},
                                {"Kd", d.gains.kd},
                                {"units", {{"Kp", "V/V"}, {"Ki", "V/(V s)"}, {"Kd", "V s/V"}}}};
  doc["gains_on_error_in_unit"] = {
      {"Kp", d.gains.kp / f},
      {"Ki", d.gains.ki / f},
      {"Kd", d.gains.kd / f},
      {"units", {{"Kp", "V/" + u}, {"Ki", "V/(" + u + " s)"}, {"Kd", "V s/" + u}}}};
  doc["sample_time_s"] = d.discretization.sample_time_s;
  doc["discretization"] = {{"IFormula", DiscreteMethodName(d.discretization.integral_method)},
                           {"DFormula", DiscreteMethodName(d.discretization.derivative_method)},
                           {"Tf_s", d.derivative_filter_s},
                           {"derivative_on", DerivativeOnName(d.controller.derivative_on)}};
  doc["discrete_pid"] = {{"kp", d.pid.kp},
                         {"i_c0", d.pid.i_c0},
                         {"i_c1", d.pid.i_c1},
                         {"d_a1", d.pid.d_a1},
                         {"d_b0", d.pid.d_b0},
                         {"d_b1", d.pid.d_b1},
                         {"law",
                          "u_k = kp e_k + I_k + D_k; I_k = I_k-1 + i_c0 e_k + i_c1 e_k-1; "
                          "D_k = d_a1 D_k-1 + d_b0 s_k + d_b1 s_k-1; e in V"}};
  doc["limits"] = {{"u_min_V", limit(d.controller.u_min_V)},
                   {"u_max_V", limit(d.controller.u_max_V)},
                   {"anti_windup", AntiWindupName(d.controller.anti_windup)},
                   {"anti_windup_law", AntiWindupLaw(d)}};
  if (d.controller.anti_windup == AntiWindup::kBackCalculation) {
    doc["limits"]["tracking_time_s"] = d.tracking_time_s;
    doc["limits"]["back_calculation_gain"] = d.back_calculation_gain;
  }
  doc["observer"] = {{"drive", ObserverDriveName(d.controller.observer_drive)},
                     {"poles_rad_per_s", d.controller.observer_poles_rad_per_s},
                     {"L", vec(d.observer_gain)},
                     {"state", "[xhat_m, vhat_m_per_s, hhat_m]"},
                     {"phi", matrix(d.observer.phi)},
                     {"gamma_u_per_V", vec(d.observer.gamma_u)},
                     {"gamma_y_per_m", vec(d.observer.gamma_y)},
                     {"hysteresis",
                      {{"alpha_d_m_per_V", d.observer.hysteresis.gain_m_per_V},
                       {"beta_per_V", d.observer.hysteresis.beta_per_V},
                       {"gamma_per_V", d.observer.hysteresis.gamma_per_V}}}};
  doc["feedforward"] = {{"law", "u = u_ref + hhat / d + PID"},
                        {"mode", LoopModeName(d.controller.mode)},
                        {"u_ref_per_setpoint", 1.0 / f},
                        {"u_ref_per_setpoint_unit", "V/" + u}};
  if (d.inverse) {  // Prandtl-Ishlinskii: the inverse operator replaces the observer
    doc["feedforward"]["law"] =
        "u = P^-1[d u_ref] + PID; P^-1[v] = sum_j weights_V_per_m[j] F_j[v], F_j[v] = "
        "max(v - thresholds_m[j], min(v + thresholds_m[j], F_j(t-))), plays from rest at 0";
    doc["feedforward"]["operator"] = {{"thresholds_V", d.model.play->thresholds},
                                      {"weights_m_per_V", d.model.play->weights}};
    doc["feedforward"]["inverse_operator"] = {{"thresholds_m", d.inverse->thresholds},
                                              {"weights_V_per_m", d.inverse->weights}};
    doc["observer"]["drive"] = "none (the inverse operator of the reference)";
  }
  doc["plant"] = StageToJson(d.model);
  doc["tuning"] = s.tuning;
  return doc;
}

void RequireFormatHolds(const ExportFormatInfo& format, const ExportSpec& s) {
  if (s.design.inverse && !format.carries_inverse_operator)
    throw InvalidArgument("--format " + format.name +
                          ": this format's law has no place for the Prandtl-Ishlinskii "
                          "feedforward (the inverse operator); export json, yaml or c-header, "
                          "or --mode pid for the PID alone");
}

std::string RenderExport(const std::string& format, const ExportSpec& s) {
  const ExportFormatInfo& info = FindExportFormat(format);
  RequireFormatHolds(info, s);
  return info.write(s);
}

namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open the file for reading");
  std::stringstream b;
  b << in.rdbuf();
  return b.str();
}

// Which format a file is in: JSON by its '{', the others by their marker line.
const ExportFormatInfo& FormatOfFile(const std::string& text, const std::string& path) {
  if (!text.empty() && text[0] == '{') return FindExportFormat("json");
  const std::string head = text.substr(0, text.find('\n'));
  for (const ExportFormatInfo& f : ExportFormats())
    if (head.find("pzt export: " + f.name + " ") != std::string::npos) return f;
  throw InputError(path, 1, "",
                   "not a file written by 'pzt export' (no 'pzt export: FORMAT' marker on its "
                   "first line)");
}

}  // namespace

ReadBack ReadExportFile(const std::string& path) {
  const std::string text = Slurp(path);
  const ExportFormatInfo& format = FormatOfFile(text, path);
  ReadBack r = format.read(text, path);
  r.format = format.name;
  return r;
}

}  // namespace pzt

#pragma once
// Tuned gains turned into the config files controllers read.
//
// The gains act on the error in volts, e = u_ref - x / d. A controller measures displacement
// in m or um, so every export converts: for an error in a unit with e_unit = f e_V
// (f = d for metres, 1e6 d for micrometres), Kp_unit = Kp / f and so on; the d used is recorded
// in every file, and every quantity is labelled with its unit.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pzt/core/indices.hpp"
#include "pzt/export/discrete.hpp"

namespace pzt {

enum class ExportFormat { kJson, kYaml, kRos2, kLinuxCnc, kMatlab, kCHeader };
const std::vector<ExportFormat>& AllExportFormats();
std::string ExportFormatName(ExportFormat format);  // "json", "yaml", "ros2", ...
ExportFormat ParseExportFormat(const std::string& name);

struct ExportSpec {
  DiscreteControllerDesign design;
  ErrorUnit unit = ErrorUnit::kMicrometre;  // of the controller's error and measurement
  std::string dof = "stage_x";              // ros2 joint / dof name
  std::string source;                       // the gains file
  nlohmann::json tuning;                    // what the gains file said of its run
};

// Reads a gains file of `pzt tune` (or any JSON with Kp, Ki, Kd). Errors name the field.
struct GainsFile {
  PidGains gains;
  bool has_plant = false;
  StageParams plant;
  nlohmann::json tuning;  // index, cost, tuner, scenario, constraints, ... as given
};
GainsFile ReadGainsFile(const std::string& path);

// The unit conversion factor f: e_unit = f e_V.
double ErrorFactor(const ExportSpec& spec);
std::string UnitName(const ExportSpec& spec);  // "m" or "um"

// The whole file in the given format.
std::string RenderExport(ExportFormat format, const ExportSpec& spec);
// Everything pzt knows, as JSON (the json format; yaml is the same tree).
nlohmann::json ExportDocument(const ExportSpec& spec);

// What a file says, read back: gains on the error in volts, d and the sample time.
struct ReadBack {
  ExportFormat format;
  PidGains gains_V;
  double d_m_per_V = 0, sample_time_s = 0;
};
ReadBack ReadExportFile(const std::string& path);

}  // namespace pzt

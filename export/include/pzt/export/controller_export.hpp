#pragma once
// Tuned gains turned into the config files controllers read.
//
// The gains act on the error in volts, e = u_ref - x / d. A controller measures displacement
// in m or um, so every export converts: for an error in a unit with e_unit = f e_V
// (f = d for metres, 1e6 d for micrometres), Kp_unit = Kp / f and so on; the d used is recorded
// in every file, and every quantity is labelled with its unit.

#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pzt/core/indices.hpp"
#include "pzt/export/discrete.hpp"
#include "pzt/export/gains_file.hpp"
#include "pzt/export/targets.hpp"

namespace pzt {

enum class ExportFormat { kJson, kYaml, kRos2, kLinuxCnc, kMatlab, kCHeader };
const std::vector<ExportFormat>& AllExportFormats();
std::string ExportFormatName(ExportFormat format);  // "json", "yaml", "ros2", ...
ExportFormat ParseExportFormat(const std::string& name);

struct ExportSpec {
  DiscreteControllerDesign design;
  LengthUnit unit = LengthUnit::kMicrometre;  // of the controller's error and measurement
  std::string dof = "stage_x";                // ros2 joint / dof name
  RosDistro ros_distro = kDefaultRosDistro;
  // The range of u_ref [V] the deployed loop will see (the tuning scenario's); the ros2 clamps
  // keep the total voltage inside the limits over it. NaN: the limits themselves.
  double reference_min_V = std::numeric_limits<double>::quiet_NaN();
  double reference_max_V = std::numeric_limits<double>::quiet_NaN();
  bool linuxcnc_error_previous_target = false;  // written into the HAL lines
  std::string source;                           // the gains file
  nlohmann::json tuning;                        // what the gains file said of its run
};

// The unit conversion factor f: e_unit = f e_V.
double ErrorFactor(const ExportSpec& spec);
std::string UnitName(const ExportSpec& spec);  // "m", "um", "mm" or "inch"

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

#pragma once
// Tuned gains turned into the config files controllers read.
//
// The gains act on the error in volts, e = u_ref - x / d. A controller measures displacement
// in m or um, so every export converts: for an error in a unit with e_unit = f e_V
// (f = d for metres, 1e6 d for micrometres), Kp_unit = Kp / f and so on; the d used is recorded
// in every file, and every quantity is labelled with its unit.

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "pzt/core/indices.hpp"
#include "pzt/export/consumer_settings.hpp"
#include "pzt/export/discrete.hpp"
#include "pzt/tune/gains_file.hpp"

namespace pzt {

struct ExportSpec;
struct ReadBack;

// One export format, registered in ExportFormats() (export/src/formats.cpp): a format is one
// row there, with its writer and reader. Its name is the one name of the format everywhere
// (--format, --target, RenderExport, ReadBack::format, the "pzt export: NAME" marker).
struct ExportFormatInfo {
  std::string name;  // --format
  // The file name's suffix after the stem, without the leading dot; distinct across formats
  // so that one directory holds them all ("controller." + extension).
  std::string extension;
  std::string target_law;  // MakeTargetLaw's name of the law its consumer runs
  std::string summary;     // one line for --help
  std::string (*write)(const ExportSpec& spec);
  // The file's fields read back; ReadExportFile sets ReadBack::format.
  ReadBack (*read)(const std::string& text, const std::string& path);
  // The Prandtl-Ishlinskii feedforward is the inverse operator: only the formats that carry
  // pzt's own law (json, yaml) and its C transcription (c-header) have a place for it.
  bool carries_inverse_operator = false;
};
const std::vector<ExportFormatInfo>& ExportFormats();
// Throws InvalidArgument naming the valid formats unless `name` is one.
const ExportFormatInfo& FindExportFormat(const std::string& name);
std::vector<std::string> ExportFormatNameList();  // {"json", "yaml", "ros2", ...}
std::string ExportFormatNames();                  // "json, yaml, ros2, ..." for messages and help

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

// The whole file in the named format (FindExportFormat's errors for an unknown name).
std::string RenderExport(const std::string& format, const ExportSpec& spec);
// Throws InvalidArgument naming --format unless the format's law can hold spec's controller
// (RenderExport checks it too; this is for refusing before a verification runs).
void RequireFormatHolds(const ExportFormatInfo& format, const ExportSpec& spec);
// The anti-windup rule of the discrete law, in words (as every pzt-law file states it).
std::string AntiWindupLaw(const DiscreteControllerDesign& design);
// Everything pzt knows, as JSON (the json format; yaml is the same tree).
nlohmann::json ExportDocument(const ExportSpec& spec);

// What a file says, read back from its own fields: gains on the error in volts, d, the sample
// time, the limits the total command is held to [V] (+-inf: none; NaN: the file does not hold
// the total, as ros2's clamps act on the PID alone, pid_clamp_V), the anti-windup (pzt's
// names) and the derivative filter Tf [s] (0: the consumer differentiates unfiltered).
struct ReadBack {
  std::string format;  // ExportFormatInfo::name
  PidGains gains_V;
  double d_m_per_V = 0, sample_time_s = 0;
  double u_min_V = std::numeric_limits<double>::quiet_NaN();
  double u_max_V = std::numeric_limits<double>::quiet_NaN();
  std::pair<double, double> pid_clamp_V = {std::numeric_limits<double>::quiet_NaN(),
                                           std::numeric_limits<double>::quiet_NaN()};
  std::string anti_windup;
  double derivative_filter_s = std::numeric_limits<double>::quiet_NaN();
};
nlohmann::json ReadBackToJson(const ReadBack& read_back);
ReadBack ReadExportFile(const std::string& path);

}  // namespace pzt

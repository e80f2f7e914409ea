// The export formats' table (ExportFormats, controller_export.hpp): adding a format is its file
// of writer and reader (render.hpp) and its row here (docs/architecture.md, "An export format").

#include <string>
#include <vector>

#include "pzt/core/errors.hpp"
#include "pzt/core/named_values.hpp"
#include "pzt/export/controller_export.hpp"
#include "pzt/io/json_io.hpp"
#include "render.hpp"

namespace pzt {

const std::vector<ExportFormatInfo>& ExportFormats() {
  // One row per format, in the order --help and the errors list them.
  static const std::vector<ExportFormatInfo> formats = {
      {"json", "json", "pzt",
       "everything pzt knows: gains, discrete coefficients, limits, observer, plant, tuning",
       [](const ExportSpec& s) { return ExportDocument(s).dump(2) + "\n"; },
       [](const std::string&, const std::string& path) {
         return render::ReadDocument(ReadJsonFile(path), path);
       },
       true},
      {"yaml", "yaml", "pzt", "the json tree as YAML (floats typed in YAML 1.1 and 1.2)",
       [](const ExportSpec& s) { return render::Yaml(ExportDocument(s)); },
       [](const std::string& text, const std::string& path) {
         return render::ReadDocument(render::ParseYaml(text, path), path);
       },
       true},
      {"ros2", "ros2.yaml", "ros2", "ros2_control pid_controller parameters (--ros-distro)",
       render::Ros2, render::ReadRos2},
      {"linuxcnc", "ini", "linuxcnc",
       "LinuxCNC pid INI section with its HAL lines (--unit: the machine unit)", render::LinuxCnc,
       render::ReadLinuxCnc},
      {"linuxcnc-hybrid", "comp", "pzt",
       "LinuxCNC HAL component of the whole hybrid law (halcompile; name it pzt_hybrid.comp)",
       render::LinuxCncComponent, render::ReadCHeader},
      {"matlab", "m", "pzt", "MATLAB / Octave script (control package)", render::Matlab,
       render::ReadMatlab},
      {"python", "py", "pzt",
       "Python module: C and the stage's G as scipy.signal dlti (python-control: tf / ss)",
       render::Python, render::ReadPython},
      {"c-header", "h", "pzt", "self-contained C99 / C++17 header (link with -lm)", render::CHeader,
       render::ReadCHeader, true},
  };
  return formats;
}

std::vector<std::string> ExportFormatNameList() {
  std::vector<std::string> names;
  for (const ExportFormatInfo& f : ExportFormats()) names.push_back(f.name);
  return names;
}

std::string ExportFormatNames() { return JoinNames(ExportFormatNameList()); }

const ExportFormatInfo& FindExportFormat(const std::string& name) {
  for (const ExportFormatInfo& f : ExportFormats())
    if (f.name == name) return f;
  throw InvalidArgument("unknown export format '" + name + "'; valid: " + ExportFormatNames());
}
nlohmann::json ReadBackToJson(const ReadBack& r) { return render::ReadBackToJson(r); }

}  // namespace pzt

#pragma once
// The writers and readers behind RenderExport / ReadExportFile, one per file format.

#include <string>

#include <nlohmann/json.hpp>

#include "pzt/export/controller_export.hpp"

namespace pzt::render {

std::string Yaml(const nlohmann::json& doc);
nlohmann::json ParseYaml(const std::string& text, const std::string& path);
std::string Ros2(const ExportSpec& spec);
std::string LinuxCnc(const ExportSpec& spec);
std::string Matlab(const ExportSpec& spec);
std::string CHeader(const ExportSpec& spec);

// Reads the gains of a ros2, linuxcnc, matlab or c-header file from the format's own fields,
// and d, the unit and Ts from its "pzt export:" marker line.
ReadBack ReadMarkers(const std::string& text, const std::string& path, ExportFormat format);

// The shortest %g form that reads back to the same double; infinities become +-1e308.
std::string Num(double v);
// A YAML 1.2 float that every loader types as one: always a '.' or an exponent, .inf for none.
std::string YamlFloat(double v);
// The first line of every non-JSON file; ReadMarkers parses d, the unit and Ts back from it.
std::string Marker(const ExportSpec& spec, const std::string& format);

}  // namespace pzt::render

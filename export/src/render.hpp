#pragma once
// The writers and readers behind RenderExport / ReadExportFile, one per file format.

#include <string>

#include <nlohmann/json.hpp>

#include "number_text.hpp"
#include "pzt/export/controller_export.hpp"

namespace pzt::render {

std::string Yaml(const nlohmann::json& doc);
nlohmann::json ParseYaml(const std::string& text, const std::string& path);
std::string Ros2(const ExportSpec& spec);
std::string LinuxCnc(const ExportSpec& spec);
std::string Matlab(const ExportSpec& spec);
std::string Python(const ExportSpec& spec);  // python.cpp
std::string CHeader(const ExportSpec& spec);
// The c-header inside a LinuxCNC HAL component (halcompile) that runs it every period.
std::string LinuxCncComponent(const ExportSpec& spec);

// The readers (readers.cpp): the gains, limits, anti-windup and Tf from the format's own
// fields; d, the unit and Ts from the "pzt export:" marker line of the non-JSON formats.
ReadBack ReadDocument(const nlohmann::json& doc, const std::string& path);
ReadBack ReadRos2(const std::string& text, const std::string& path);
ReadBack ReadLinuxCnc(const std::string& text, const std::string& path);
ReadBack ReadMatlab(const std::string& text, const std::string& path);
ReadBack ReadCHeader(const std::string& text, const std::string& path);
ReadBack ReadPython(const std::string& text, const std::string& path);
nlohmann::json ReadBackToJson(const ReadBack& read_back);

// The readers' tools (readers.cpp), for every format's reader. kNumber: a regex group that
// matches what Num writes (and the C header's HUGE_VAL).
inline const std::string kNumber = "([-+0-9.eEinfINFHUGE_VAL]+)";
// The number / text of pattern's first group; InputError "missing" naming field without one.
double RegexNumber(const std::string& text, const std::string& pattern, const std::string& path,
                   const std::string& field);
std::string RegexText(const std::string& text, const std::string& pattern, const std::string& path,
                      const std::string& field);
// d, Ts and the unit factor f (e_unit = f e_V) from the "pzt export:" marker line.
ReadBack FromMarker(const std::string& text, const std::string& path, double* f);

// A float that YAML 1.1 and 1.2 loaders both type as one: always a '.' (1.0e-05, 150.0), .inf.
std::string YamlFloat(double v);
// The first line of every non-JSON file; the readers parse d, the unit and Ts back from it.
std::string Marker(const ExportSpec& spec, const std::string& format);

}  // namespace pzt::render

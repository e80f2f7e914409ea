#include "pzt/identify/stage_log.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "pzt/core/errors.hpp"
#include "pzt/core/parse.hpp"
#include "pzt/core/table.hpp"

namespace pzt::identify {

namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

struct Unit {
  double factor;   // to SI
  const char* si;  // the SI unit it converts to: which quantity the column holds
};

// Inputs are voltages (the piezo stage) or forces (the Bouc-Wen oscillator).
const std::map<std::string, std::map<std::string, Unit>>& Units() {
  static const std::map<std::string, std::map<std::string, Unit>> units = {
      {"time", {{"s", {1.0, "s"}}, {"ms", {1e-3, "s"}}, {"us", {1e-6, "s"}}}},
      {"input",
       {{"v", {1.0, "V"}},
        {"mv", {1e-3, "V"}},
        {"kv", {1e3, "V"}},
        {"n", {1.0, "N"}},
        {"mn", {1e-3, "N"}},
        {"kn", {1e3, "N"}}}},
      {"output",
       {{"m", {1.0, "m"}}, {"mm", {1e-3, "m"}}, {"um", {1e-6, "m"}}, {"nm", {1e-9, "m"}}}}};
  return units;
}

const Unit& FindUnit(const std::string& kind, const std::string& unit) {
  const auto& table = Units().at(kind);
  auto it = table.find(Lower(unit));
  if (it != table.end()) return it->second;
  std::string valid;
  for (const auto& entry : table) valid += (valid.empty() ? "" : ", ") + entry.first;
  throw InvalidArgument("unknown " + kind + " unit '" + unit + "'; valid: " + valid);
}

// "displacement_um" -> ("displacement", "um"); no known suffix -> (name, "").
std::pair<std::string, std::string> SplitUnit(const std::string& kind, const std::string& name) {
  const std::string lower = Lower(name);
  const size_t cut = lower.rfind('_');
  if (cut != std::string::npos) {
    const std::string suffix = lower.substr(cut + 1);
    if (Units().at(kind).count(suffix)) return {lower.substr(0, cut), suffix};
  }
  return {lower, ""};
}

const std::vector<std::string>& DefaultNames(const std::string& kind) {
  static const std::map<std::string, std::vector<std::string>> names = {
      {"time", {"t", "time"}},
      {"input", {"u", "voltage", "input", "u_in", "v_in"}},
      {"output", {"x", "y", "displacement", "position", "output"}}};
  return names.at(kind);
}

// Column index or -1 when `requested` is empty and no header name matches.
int LocateColumn(const Table& table, const std::string& kind, const std::string& requested) {
  if (!requested.empty()) return FindColumn(table, requested);
  for (size_t c = 0; c < table.header.size(); ++c) {
    const std::string base = SplitUnit(kind, table.header[c]).first;
    const auto& names = DefaultNames(kind);
    if (std::find(names.begin(), names.end(), base) != names.end()) return static_cast<int>(c);
  }
  return -1;
}

// The column's unit: the override, else the header's suffix; nullptr when neither gives one.
const Unit* ColumnUnit(const Table& table, const std::string& kind, int column,
                       const std::string& override_unit) {
  if (!override_unit.empty()) return &FindUnit(kind, override_unit);
  if (column < static_cast<int>(table.header.size())) {
    const std::string suffix = SplitUnit(kind, table.header[column]).second;
    if (!suffix.empty()) return &Units().at(kind).at(suffix);
  }
  return nullptr;
}

double ColumnFactor(const Table& table, const std::string& kind, int column,
                    const std::string& override_unit) {
  const Unit* unit = ColumnUnit(table, kind, column, override_unit);
  return unit ? unit->factor : 1.0;
}

std::string Label(const Table& table, int column) {
  std::string label = "column " + std::to_string(column + 1);
  if (column < static_cast<int>(table.header.size()) && !table.header[column].empty())
    label += " (" + Printable(table.header[column]) + ")";
  return label;
}

}  // namespace

double StageLog::MedianInterval_s() const {
  std::vector<double> dt(t_s.size() > 1 ? t_s.size() - 1 : 0);
  for (size_t i = 0; i + 1 < t_s.size(); ++i) dt[i] = t_s[i + 1] - t_s[i];
  if (dt.empty()) return 0.0;
  std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
  return dt[dt.size() / 2];
}

double UnitFactor(const std::string& kind, const std::string& unit) {
  return FindUnit(kind, unit).factor;
}

void LogReadOptions::Validate() const {
  if (!(rate_Hz >= 0 && std::isfinite(rate_Hz)))
    ThrowViolation("LogReadOptions::rate_Hz", rate_Hz, "rate_Hz >= 0 (0: read a time column)");
  if (min_samples < 3) ThrowViolation("LogReadOptions::min_samples", min_samples, ">= 3");
  if (!time_unit.empty()) UnitFactor("time", time_unit);
  if (!input_unit.empty()) UnitFactor("input", input_unit);
  if (!output_unit.empty()) UnitFactor("output", output_unit);
}

void CheckStageLog(const StageLog& log, size_t min_samples) {
  const size_t n = log.t_s.size();
  if (log.u_V.size() != n || log.y_m.size() != n)
    throw InputError(log.file, 0, "", "time, input and output columns differ in length");
  auto line_of = [&](size_t i) { return i < log.line.size() ? log.line[i] : 0; };
  if (n < min_samples)
    throw InputError(log.file, line_of(n ? n - 1 : 0), "",
                     "has " + std::to_string(n) + " samples; identification needs at least " +
                         std::to_string(min_samples));
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(log.t_s[i]) || !std::isfinite(log.u_V[i]) || !std::isfinite(log.y_m[i]))
      throw InputError(log.file, line_of(i), "", "value is NaN or infinite");
    if (i > 0 && !(log.t_s[i] > log.t_s[i - 1]))
      throw InputError(log.file, line_of(i), "time",
                       "time does not increase (" + std::to_string(log.t_s[i]) + " s after " +
                           std::to_string(log.t_s[i - 1]) + " s)");
  }
}

StageLog ReadStageLog(const std::string& path, const LogReadOptions& options) {
  options.Validate();
  const Table table = ReadTable(path);
  const int in = LocateColumn(table, "input", options.input_column);
  const int out = LocateColumn(table, "output", options.output_column);
  const int time = options.rate_Hz > 0 ? -1 : LocateColumn(table, "time", options.time_column);
  auto missing = [&](const std::string& what, const std::string& flag) {
    throw InputError(
        path, 0, what,
        "no such column found (header: " +
            (table.header.empty() || table.header[0].empty() ? std::string("none") : "present") +
            "); name it with " + flag);
  };
  if (in < 0) missing("input", "--input-col NAME|INDEX");
  if (out < 0) missing("output", "--output-col NAME|INDEX");
  if (time < 0 && options.rate_Hz <= 0) missing("time", "--time-col NAME|INDEX or --rate HZ");
  // One column in two roles (--input-col 2 --output-col voltage_V): refused, not fitted.
  const std::pair<int, const char*> roles[] = {
      {time, "--time-col"}, {in, "--input-col"}, {out, "--output-col"}};
  for (size_t a = 0; a < 3; ++a)
    for (size_t b = a + 1; b < 3; ++b)
      if (roles[a].first >= 0 && roles[a].first == roles[b].first)
        throw InputError(path, 0, "",
                         std::string(roles[a].second) + " and " + roles[b].second +
                             " are the same column, " + Label(table, roles[a].first) +
                             "; each must be a different column");

  StageLog log;
  log.file = path;
  log.line = table.line_of_row;
  const Unit* input_unit = ColumnUnit(table, "input", in, options.input_unit);
  const double u_factor = input_unit ? input_unit->factor : 1.0;
  log.input_unit = input_unit ? input_unit->si : "";
  log.input_label = Label(table, in);
  const double y_factor = ColumnFactor(table, "output", out, options.output_unit);
  for (double u : table.columns[in]) log.u_V.push_back(u * u_factor);
  for (double y : table.columns[out]) log.y_m.push_back(y * y_factor);
  if (time >= 0) {
    const double t_factor = ColumnFactor(table, "time", time, options.time_unit);
    for (double t : table.columns[time]) log.t_s.push_back(t * t_factor);
    for (size_t i = 1; i < log.t_s.size(); ++i)
      if (!(log.t_s[i] > log.t_s[i - 1]))
        throw InputError(path, log.line[i], Label(table, time),
                         "time does not increase (" + std::to_string(table.columns[time][i]) +
                             " after " + std::to_string(table.columns[time][i - 1]) + " on line " +
                             std::to_string(log.line[i - 1]) + ")");
  } else {
    for (size_t i = 0; i < table.rows(); ++i) log.t_s.push_back(i / options.rate_Hz);
  }
  CheckStageLog(log, options.min_samples);
  return log;
}

void WriteStageLog(const std::string& path, const StageLog& log) {
  WriteCsvAtomically(path, {"t_s", "voltage_V", "displacement_m"}, {&log.t_s, &log.u_V, &log.y_m});
}

}  // namespace pzt::identify

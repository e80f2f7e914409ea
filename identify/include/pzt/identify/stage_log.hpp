#pragma once
// Logs of an input (a stage's voltage, an oscillator's force) and measured displacement, read
// from the text files instruments and `pzt simulate` write, converted to SI units. Nothing is
// resampled or dropped: a problem in the file is an InputError naming the file, line and column.

#include <string>
#include <vector>

namespace pzt::identify {

struct StageLog {
  std::string file;
  std::vector<double> t_s;  // strictly increasing [s]
  // The input in SI: the applied voltage [V] for the piezo stage, the force [N] for the
  // Bouc-Wen oscillator. input_unit: what the file declared ("V" or "N", from the column's
  // suffix or --input-unit), "" when it declared nothing; input_label: "column 2 (u_N)".
  std::vector<double> u_V;
  std::string input_unit, input_label;
  std::vector<double> y_m;  // measured displacement [m]
  std::vector<int> line;    // 1-based file line of every sample (0 for generated logs)
  size_t size() const { return t_s.size(); }
  double MedianInterval_s() const;
};

struct LogReadOptions {
  // Columns by header name (case-insensitive) or 1-based index. Empty: the first header whose
  // name without its unit suffix is t/time, u/voltage/input, x/y/displacement/position/output.
  std::string time_column, input_column, output_column;
  // Sample rate [Hz] of a log without a time column; t = i / rate_Hz. 0: a time column is needed.
  double rate_Hz = 0.0;
  // Units overriding the header suffix: time s|ms|us, input V|mV|kV (a voltage) or N|mN|kN (a
  // force), output m|mm|um|nm. Empty: the suffix of the column name (t_ms, u_N,
  // displacement_um), else s, the model's input unit and m.
  std::string time_unit, input_unit, output_unit;
  size_t min_samples = 20;  // fewer samples than this is an error
  void Validate() const;
};

StageLog ReadStageLog(const std::string& path, const LogReadOptions& options = {});

// Checks a log built in memory (lengths, finite values, increasing time, min_samples) with the
// same messages as ReadStageLog.
void CheckStageLog(const StageLog& log, size_t min_samples = 20);

// CSV with columns t_s, voltage_V, displacement_m, written atomically.
void WriteStageLog(const std::string& path, const StageLog& log);

// Factor from a unit name to SI for the given kind ("time", "input", "output"); throws
// InvalidArgument listing the valid names.
double UnitFactor(const std::string& kind, const std::string& unit);

}  // namespace pzt::identify

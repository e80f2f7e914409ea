#pragma once
// Logs of applied voltage and measured displacement, read from the text files instruments and
// `pzt simulate` write, converted to SI units. Nothing is resampled or dropped: a problem in
// the file is an InputError naming the file, line and column.

#include <string>
#include <vector>

namespace pzt::identify {

struct StageLog {
  std::string file;
  std::vector<double> t_s;  // strictly increasing [s]
  std::vector<double> u_V;  // applied voltage [V]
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
  // Units overriding the header suffix: time s|ms|us, input V|mV|kV, output m|mm|um|nm. Empty:
  // the suffix of the column name (t_ms, displacement_um), else s, V and m.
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

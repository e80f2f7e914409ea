#pragma once
// Logs of an input (a stage's voltage, an oscillator's force) and measured displacement, read
// from the text files instruments and `pzt simulate` write, converted to SI units. Nothing is
// resampled or dropped: a problem in the file is an InputError naming the file, line and column.

#include <string>
#include <vector>

#include "pzt/core/named_values.hpp"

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
  // A segment of a log split at its time gaps (SplitAtGaps): which samples and lines, e.g.
  // "samples 5001-10001 (lines 5003-10003), after a 2.1 ms gap"; "" for a whole log.
  std::string segment;
  // The segment starts after a gap, mid-run: --initial-state auto estimates its state.
  bool after_gap = false;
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

// A time step far above the median one: rows lost, or the recording paused.
struct TimeGap {
  size_t index = 0;  // the first sample after the gap
  int line = 0;      // its file line (0: a log built in memory)
  double step_s = 0.0, median_step_s = 0.0;
};

// How identify treats gaps (docs/identify.md, "Gaps in the time column"): split the log into
// segments fitted as separate logs with their own initial states, refuse the log, or integrate
// through the gap with the input interpolated across it.
enum class GapHandling { kSplit, kRefuse, kIgnore };
inline constexpr NamedValue<GapHandling> kGapHandlingNames[] = {{GapHandling::kSplit, "split"},
                                                                {GapHandling::kRefuse, "refuse"},
                                                                {GapHandling::kIgnore, "ignore"}};
GapHandling ParseGapHandling(const std::string& name);
std::string GapHandlingName(GapHandling handling);

struct GapOptions {
  GapHandling handling = GapHandling::kSplit;
  // A time step above gap_factor times the median step (to rounding) is a gap. 5: up to four
  // consecutive dropped rows (a step of 5x the median) are integrated through as before.
  double gap_factor = 5.0;
  // Segments shorter than this are not fitted (they say too little about the model).
  size_t min_segment_samples = 20;
  // Why gaps are integrated through under kIgnore, for the note.
  std::string ignored_because =
      "--gaps ignore; --gaps split fits the segments with their own initial states";
  void Validate() const;
};

// The gaps of a log: time steps above gap_factor times its median step.
std::vector<TimeGap> FindTimeGaps(const StageLog& log, double gap_factor);

// "line 5003 (t = 0.5 s): a time step of 2.1 ms, 21x the median step of 0.1 ms"
std::string DescribeGap(const StageLog& log, const TimeGap& gap);

// The log cut at its gaps into segments (segment and after_gap set, samples as they were);
// segments shorter than min_segment_samples are left out. No gap: the log itself.
std::vector<StageLog> SplitAtGaps(const StageLog& log, const std::vector<TimeGap>& gaps,
                                  size_t min_segment_samples);

// The logs as options say: split (notes say where and what was left out), refused (an
// InputError naming the file and line of the first gap) or kept (notes say where). notes
// gets one sentence per log with gaps.
std::vector<StageLog> HandleGaps(std::vector<StageLog> logs, const GapOptions& options,
                                 std::vector<std::string>* notes);

// Factor from a unit name to SI for the given kind ("time", "input", "output"); throws
// InvalidArgument listing the valid names.
double UnitFactor(const std::string& kind, const std::string& unit);

}  // namespace pzt::identify

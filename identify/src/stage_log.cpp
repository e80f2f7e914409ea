#include "pzt/identify/stage_log.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/io/parse.hpp"
#include "pzt/io/table.hpp"

namespace pzt::identify {

namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

const SiUnit& FindUnit(const std::string& kind, const std::string& unit) {
  const auto& table = UnitsOf(kind);
  auto it = table.find(Lower(unit));
  if (it != table.end()) return it->second;
  std::string valid;
  for (const auto& entry : table) valid += (valid.empty() ? "" : ", ") + entry.first;
  throw InvalidArgument("unknown " + kind + " unit '" + unit + "'; valid: " + valid);
}

// "displacement_um", "Pos (um)", "Pos [µm]" -> {"displacement" or "pos", "um"}; a '_' suffix
// counts only when it is a unit of this kind, a bracketed one always (known or not).
ColumnName SplitUnit(const std::string& kind, const std::string& name) {
  return SplitColumnName(name, [&](const std::string& unit) { return UnitsOf(kind).count(unit); });
}

const std::vector<std::string>& DefaultNames(const std::string& kind) {
  static const std::map<std::string, std::vector<std::string>> names = {
      {"time", {"t", "time"}},
      {"input", {"u", "voltage", "input", "u_in", "v_in"}},
      {"output", {"x", "y", "displacement", "position", "pos", "output"}}};
  return names.at(kind);
}

// Column index or -1 when `requested` is empty and no header name matches.
int LocateColumn(const Table& table, const std::string& kind, const std::string& requested) {
  if (!requested.empty()) return FindColumn(table, requested);
  for (size_t c = 0; c < table.header.size(); ++c) {
    const std::string base = SplitUnit(kind, table.header[c]).base;
    const auto& names = DefaultNames(kind);
    if (std::find(names.begin(), names.end(), base) != names.end()) return static_cast<int>(c);
  }
  return -1;
}

std::string Label(const Table& table, int column);

// The column's unit: the override, else the one its name declares; nullptr when neither gives
// one. A declared unit this kind does not know ("Pos (inch)") is an InputError, not a silent 1.
const SiUnit* ColumnUnit(const Table& table, const std::string& kind, int column,
                         const std::string& override_unit) {
  if (!override_unit.empty()) return &FindUnit(kind, override_unit);
  if (column < static_cast<int>(table.header.size())) {
    const ColumnName name = SplitUnit(kind, table.header[column]);
    if (name.unit.empty()) return nullptr;
    const auto& units = UnitsOf(kind);
    if (const auto it = units.find(name.unit); it != units.end()) return &it->second;
    std::string valid;
    for (const auto& entry : units) valid += (valid.empty() ? "" : ", ") + entry.first;
    throw InputError(table.file, 0, Label(table, column),
                     "declares the unit '" + Printable(name.unit) + "', not a " + kind +
                         " unit pzt knows (" + valid + "); give it with --" + kind + "-unit");
  }
  return nullptr;
}

double ColumnFactor(const Table& table, const std::string& kind, int column,
                    const std::string& override_unit) {
  const SiUnit* unit = ColumnUnit(table, kind, column, override_unit);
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
    std::string found;
    for (size_t c = 0; c < table.columns.size(); ++c)
      found += (c ? ", " : "") + Label(table, static_cast<int>(c));
    throw InputError(
        path, 0, what,
        "no " + what + " column found by name among " + found + "; name it with " + flag);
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
  const SiUnit* input_unit = ColumnUnit(table, "input", in, options.input_unit);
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

GapHandling ParseGapHandling(const std::string& name) {
  return ParseName(kGapHandlingNames, "--gaps", name);
}
std::string GapHandlingName(GapHandling handling) { return NameOf(kGapHandlingNames, handling); }

void GapOptions::Validate() const {
  if (!(gap_factor > 1 && std::isfinite(gap_factor)))
    ThrowViolation("--gap-factor", gap_factor, "> 1 (a gap is a step this many times the median)");
  if (min_segment_samples < 3)
    ThrowViolation("GapOptions::min_segment_samples", min_segment_samples, ">= 3");
}

std::vector<TimeGap> FindTimeGaps(const StageLog& log, double gap_factor) {
  std::vector<TimeGap> gaps;
  const double median = log.MedianInterval_s();
  if (!(median > 0)) return gaps;
  for (size_t i = 1; i < log.size(); ++i) {
    const double step = log.t_s[i] - log.t_s[i - 1];
    // Relative 1e-9: four dropped rows of a 10 kHz log (0.3005 - 0.3) are 5x, not a gap.
    if (step > gap_factor * median * (1.0 + 1e-9))
      gaps.push_back({i, i < log.line.size() ? log.line[i] : 0, step, median});
  }
  return gaps;
}

namespace {

// 3 significant digits in s, ms or us.
std::string Duration(double seconds) {
  std::ostringstream out;
  out.precision(3);
  const double a = std::abs(seconds);
  if (a >= 1.0 || a == 0.0)
    out << seconds << " s";
  else if (a >= 1e-3)
    out << seconds * 1e3 << " ms";
  else
    out << seconds * 1e6 << " us";
  return out.str();
}

std::string Where(const StageLog& log, size_t i) {
  std::ostringstream out;
  out.precision(6);
  if (i < log.line.size() && log.line[i] > 0) out << "line " << log.line[i] << ", ";
  out << "sample " << i + 1 << " (t = " << log.t_s[i] << " s)";
  return out.str();
}

}  // namespace

std::string DescribeGap(const StageLog& log, const TimeGap& gap) {
  std::ostringstream out;
  out.precision(3);
  out << Where(log, gap.index) << ": a time step of " << Duration(gap.step_s) << ", "
      << gap.step_s / gap.median_step_s << "x the median step of " << Duration(gap.median_step_s);
  return out.str();
}

std::vector<StageLog> SplitAtGaps(const StageLog& log, const std::vector<TimeGap>& gaps,
                                  size_t min_segment_samples) {
  if (gaps.empty()) return {log};
  std::vector<StageLog> segments;
  std::vector<size_t> cuts = {0};
  for (const TimeGap& g : gaps) cuts.push_back(g.index);
  cuts.push_back(log.size());
  for (size_t s = 0; s + 1 < cuts.size(); ++s) {
    const size_t begin = cuts[s], end = cuts[s + 1];
    if (end - begin < min_segment_samples) continue;
    StageLog segment;
    segment.file = log.file;
    segment.input_unit = log.input_unit;
    segment.input_label = log.input_label;
    segment.after_gap = s > 0;
    auto part = [&](const auto& v) {
      using V = std::decay_t<decltype(v)>;
      return v.size() == log.size() ? V(v.begin() + begin, v.begin() + end) : V();
    };
    segment.t_s = part(log.t_s);
    segment.u_V = part(log.u_V);
    segment.y_m = part(log.y_m);
    segment.line = part(log.line);
    std::ostringstream what;
    what << "samples " << begin + 1 << "-" << end;
    if (!segment.line.empty() && segment.line.front() > 0)
      what << " (lines " << segment.line.front() << "-" << segment.line.back() << ")";
    if (s > 0) what << ", after a gap of " << Duration(gaps[s - 1].step_s);
    segment.segment = what.str();
    segments.push_back(std::move(segment));
  }
  return segments;
}

std::vector<StageLog> HandleGaps(std::vector<StageLog> logs, const GapOptions& options,
                                 std::vector<std::string>* notes) {
  options.Validate();
  std::vector<StageLog> handled;
  for (StageLog& log : logs) {
    const std::vector<TimeGap> gaps = FindTimeGaps(log, options.gap_factor);
    if (gaps.empty()) {
      handled.push_back(std::move(log));
      continue;
    }
    std::ostringstream what;
    what << log.file << ": " << gaps.size() << (gaps.size() == 1 ? " gap" : " gaps")
         << " in the time column (steps above " << options.gap_factor
         << "x the median, --gap-factor): " << DescribeGap(log, gaps.front());
    if (gaps.size() > 1)
      what << "; the largest " << [&] {
        const TimeGap* largest = &gaps.front();
        for (const TimeGap& g : gaps)
          if (g.step_s > largest->step_s) largest = &g;
        return DescribeGap(log, *largest);
      }();
    if (options.handling == GapHandling::kRefuse)
      throw InputError(log.file, gaps.front().line, "time",
                       DescribeGap(log, gaps.front()) + " (" + std::to_string(gaps.size()) +
                           (gaps.size() == 1 ? " gap" : " gaps") +
                           " in this log; --gaps split fits the segments between gaps with "
                           "their own initial states, --gaps ignore integrates through them)");
    if (options.handling == GapHandling::kIgnore) {
      what << "; integrated through with the input interpolated across "
           << (gaps.size() == 1 ? "it" : "them") << " (" << options.ignored_because << ")";
      if (notes) notes->push_back(what.str());
      handled.push_back(std::move(log));
      continue;
    }
    std::vector<StageLog> segments = SplitAtGaps(log, gaps, options.min_segment_samples);
    what << "; split into " << segments.size() << " segment" << (segments.size() == 1 ? "" : "s")
         << " fitted as separate logs sharing the model's parameters, each after a gap with its "
            "own initial state (--gaps split)";
    const size_t left_out = gaps.size() + 1 - segments.size();
    if (left_out > 0)
      what << "; " << left_out << " segment" << (left_out == 1 ? "" : "s") << " shorter than "
           << options.min_segment_samples << " samples left out";
    if (segments.empty())
      throw InputError(log.file, gaps.front().line, "time",
                       "every segment between its " + std::to_string(gaps.size()) +
                           " time gaps is shorter than " +
                           std::to_string(options.min_segment_samples) + " samples (" +
                           DescribeGap(log, gaps.front()) + "); --gaps ignore fits it whole");
    if (notes) notes->push_back(what.str());
    for (StageLog& s : segments) handled.push_back(std::move(s));
  }
  return handled;
}

void WriteStageLog(const std::string& path, const StageLog& log) {
  WriteCsvAtomically(path, {"t_s", "voltage_V", "displacement_m"}, {&log.t_s, &log.u_V, &log.y_m});
}

}  // namespace pzt::identify

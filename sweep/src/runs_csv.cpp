// runs.csv and histories.csv: a sweep's records as tables that csv readers, pandas and MATLAB
// take as they are (one column per gain, one row per history point), and the packed runs.csv
// of earlier versions read back (records.hpp).

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/io/parse.hpp"
#include "pzt/io/table.hpp"
#include "pzt/sweep/records.hpp"
#include "pzt/sweep/stats.hpp"

namespace pzt::sweep {

namespace {

// runs.csv: these, the gains, the run's columns, the targets' columns.
const std::vector<std::string>& KeyColumns() {
  static const std::vector<std::string> columns = {"tuner", "index", "seed", "run_seed",
                                                   "best_cost"};
  return columns;
}
const std::vector<std::string>& RunColumns() {
  static const std::vector<std::string> columns = {"evaluations", "wall_time_s", "termination",
                                                   "native_code"};
  return columns;
}
// The packed cells of the runs.csv written before histories.csv: "g1 g2 g3", "E1:B1 E2:B2".
constexpr const char* kPackedGains = "gains";
constexpr const char* kPackedHistory = "history";
const std::vector<std::string>& HistoryColumns() {
  static const std::vector<std::string> columns = {"tuner",    "index",      "seed",
                                                   "run_seed", "evaluation", "best_cost"};
  return columns;
}

std::string TargetColumn(double eps) {
  char text[32];
  std::snprintf(text, sizeof text, "evals_to_eps_%.0e", eps);
  return text;
}
bool IsTargetColumn(const std::string& name) { return name.rfind("evals_to_eps_", 0) == 0; }

bool IsFixedColumn(const std::string& name) {
  const auto in = [&](const std::vector<std::string>& v) {
    return std::find(v.begin(), v.end(), name) != v.end();
  };
  return in(KeyColumns()) || in(RunColumns()) || name == kPackedGains || name == kPackedHistory ||
         IsTargetColumn(name);
}

// The header names of `count` gains: the problem's names where they are usable as columns.
std::vector<std::string> GainColumns(const std::vector<std::string>& names, size_t count) {
  std::vector<std::string> columns;
  std::set<std::string> used;
  for (size_t i = 0; i < count; ++i) {
    std::string name = i < names.size() ? names[i] : "";
    if (name.empty() || name.find_first_of(",\"\r\n") != std::string::npos)
      name = "gain_" + std::to_string(i + 1);
    if (IsFixedColumn(name) || used.count(name)) name = "gain_" + name;
    used.insert(name);
    columns.push_back(name);
  }
  return columns;
}

// %.17g round-trips every double, so rewriting a file read back changes nothing.
std::string Exact(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

std::vector<std::string> Split(const std::string& line, char delimiter) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, delimiter)) cells.push_back(cell);
  if (!line.empty() && line.back() == delimiter) cells.emplace_back();
  return cells;
}

long CellLong(const std::string& text, const char* column, long min) {
  return static_cast<long>(ToInteger(text, column, min, std::numeric_limits<long>::max()));
}

std::vector<size_t> ColumnsAt(const std::vector<std::string>& header,
                              const std::vector<std::string>& names, const std::string& path,
                              const char* what) {
  std::vector<size_t> at;
  for (const std::string& name : names) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw InputError(path, 1, name, std::string("missing column of ") + what);
    at.push_back(static_cast<size_t>(it - header.begin()));
  }
  return at;
}

RunKey ParseKey(const std::string& tuner, const std::string& index, const std::string& seed) {
  if (tuner.empty()) throw InvalidArgument("tuner: empty");
  return {tuner, ParseIndexKind(index), static_cast<int>(ToInteger(seed, "seed", 1, INT32_MAX))};
}

std::vector<tune::HistoryPoint> ParsePackedHistory(const std::string& text) {
  std::vector<tune::HistoryPoint> history;
  for (const std::string& item : Split(text, ' ')) {
    if (item.empty()) continue;
    const size_t colon = item.find(':');
    if (colon == std::string::npos)
      throw InvalidArgument("history: '" + Printable(item) + "' is not EVALS:BEST");
    history.push_back({CellLong(item.substr(0, colon), "history", 1),
                       ToDouble(item.substr(colon + 1), "history")});
  }
  return history;
}

std::vector<double> ParsePackedGains(const std::string& text) {
  std::vector<double> gains;
  for (const std::string& item : Split(text, ' '))
    if (!item.empty()) gains.push_back(ToDouble(item, "gains"));
  return gains;
}

// The leading non-empty gain cells (a gain after an empty cell is damage).
std::vector<double> ParseGainCells(const std::vector<std::string>& cells,
                                   const std::vector<size_t>& at,
                                   const std::vector<std::string>& names) {
  std::vector<double> gains;
  for (size_t i = 0; i < at.size(); ++i) {
    if (cells[at[i]].empty()) {
      for (size_t j = i + 1; j < at.size(); ++j)
        if (!cells[at[j]].empty()) throw InvalidArgument(names[i] + ": empty");
      break;
    }
    gains.push_back(ToDouble(cells[at[i]], names[i]));
  }
  return gains;
}

// A run's history as histories.csv gives it; `problem` when a line of it is damaged.
struct HistoryRows {
  std::uint64_t run_seed = 0;
  std::vector<tune::HistoryPoint> points;
  std::string problem;
};

std::map<RunKey, HistoryRows> ReadHistories(const std::string& path,
                                            std::vector<DamagedRow>* damaged) {
  std::map<RunKey, HistoryRows> runs;
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line)) return runs;
  const std::vector<std::string> header = Split(line, ',');
  const std::vector<size_t> at = ColumnsAt(header, HistoryColumns(), path, "a histories.csv");
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = Split(line, ',');
    const std::string where = path + ":" + std::to_string(number) + ": ";
    RunKey key;
    try {
      if (cells.size() <= *std::max_element(at.begin(), at.begin() + 3))
        throw InvalidArgument(std::to_string(cells.size()) + " cells");
      key = ParseKey(cells[at[0]], cells[at[1]], cells[at[2]]);
    } catch (const std::exception& e) {  // a line of no run: its run lacks a point, if any
      if (!damaged) throw InputError(path, number, "", std::string("unreadable: ") + e.what());
      damaged->push_back({0, where + "unreadable history line: " + e.what()});
      continue;
    }
    HistoryRows& run = runs[key];
    if (!run.problem.empty()) continue;
    try {
      if (cells.size() != header.size())
        throw InvalidArgument(std::to_string(cells.size()) + " cells for " +
                              std::to_string(header.size()) + " columns");
      std::uint64_t run_seed = 0;
      if (const std::string problem = ParseUnsigned(cells[at[3]], &run_seed); !problem.empty())
        throw InvalidArgument("run_seed: " + problem);
      if (!run.points.empty() && run_seed != run.run_seed)
        throw InvalidArgument("run_seed differs from the run's earlier lines");
      run.run_seed = run_seed;
      run.points.push_back(
          {CellLong(cells[at[4]], "evaluation", 1), ToDouble(cells[at[5]], "best_cost")});
    } catch (const std::exception& e) {
      run.problem = where + e.what();
    }
  }
  return runs;
}

RunRecord ParseRunCells(const std::vector<std::string>& cells, const std::vector<size_t>& key_at,
                        const std::vector<size_t>& run_at) {
  RunRecord r;
  r.key = ParseKey(cells[key_at[0]], cells[key_at[1]], cells[key_at[2]]);
  if (const std::string problem = ParseUnsigned(cells[key_at[3]], &r.run_seed); !problem.empty())
    throw InvalidArgument("run_seed: " + problem);
  r.best_cost = ToDouble(cells[key_at[4]], "best_cost");
  r.evaluations = CellLong(cells[run_at[0]], "evaluations", 0);
  r.wall_time_s = ToDouble(cells[run_at[1]], "wall_time_s");
  if (r.wall_time_s < 0) throw InvalidArgument("wall_time_s: negative");
  r.termination = cells[run_at[2]];
  if (r.termination.empty()) throw InvalidArgument("termination: empty");
  r.native_code =
      static_cast<int>(ToInteger(cells[run_at[3]], "native_code", INT32_MIN, INT32_MAX));
  return r;
}

// A row cut inside a cell can still parse; its history must then fail to add up.
void CheckHistory(const RunRecord& r) {
  if (r.gains.empty()) throw InvalidArgument("gains: empty");
  for (size_t i = 1; i < r.history.size(); ++i)
    if (!(r.history[i].evaluations > r.history[i - 1].evaluations))
      throw InvalidArgument("history: evaluations do not increase");
  if (r.history.empty() || r.history.back().best != r.best_cost ||
      r.history.back().evaluations > r.evaluations)
    throw InvalidArgument("history: does not end at best_cost within the evaluations");
}

}  // namespace

std::string HistoriesPath(const std::string& runs_path) {
  const std::string suffix = "runs.csv";
  if (runs_path.size() >= suffix.size() &&
      runs_path.compare(runs_path.size() - suffix.size(), suffix.size(), suffix) == 0)
    return runs_path.substr(0, runs_path.size() - suffix.size()) + "histories.csv";
  return runs_path + ".histories.csv";
}

std::string RunsCsv(std::vector<RunRecord> runs, const BestKnown& best_known,
                    const std::vector<std::string>& gain_names) {
  runs = Canonical(std::move(runs));
  const Targets targets = ComputeTargets(runs, best_known);
  size_t gain_count = gain_names.size();
  for (const auto& r : runs) gain_count = std::max(gain_count, r.gains.size());
  std::ostringstream out;
  for (const auto& c : KeyColumns()) out << c << ",";
  for (const auto& c : GainColumns(gain_names, gain_count)) out << c << ",";
  for (const auto& c : RunColumns()) out << c << ",";
  for (size_t i = 0; i < TargetPrecisions().size(); ++i)
    out << TargetColumn(TargetPrecisions()[i]) << (i + 1 < TargetPrecisions().size() ? "," : "\n");
  char wall[32];
  for (const auto& r : runs) {
    std::snprintf(wall, sizeof wall, "%.6g", r.wall_time_s);
    out << r.key.tuner << "," << IndexName(r.key.index) << "," << r.key.seed << "," << r.run_seed
        << "," << Exact(r.best_cost) << ",";
    for (size_t i = 0; i < gain_count; ++i)
      out << (i < r.gains.size() ? Exact(r.gains[i]) : "") << ",";
    out << r.evaluations << "," << wall << "," << r.termination << "," << r.native_code;
    for (double target : targets.at(r.key.index)) {
      out << ",";
      if (const long e = EvaluationsToReach(r.history, target); e >= 0) out << e;
    }
    out << "\n";
  }
  return out.str();
}

std::string HistoriesCsv(std::vector<RunRecord> runs) {
  runs = Canonical(std::move(runs));
  std::ostringstream out;
  const auto& c = HistoryColumns();
  for (size_t i = 0; i < c.size(); ++i) out << c[i] << (i + 1 < c.size() ? "," : "\n");
  for (const auto& r : runs)
    for (const auto& h : r.history)
      out << r.key.tuner << "," << IndexName(r.key.index) << "," << r.key.seed << "," << r.run_seed
          << "," << h.evaluations << "," << Exact(h.best) << "\n";
  return out.str();
}

void WriteRunsFiles(const std::string& runs_path, const std::vector<RunRecord>& runs,
                    const BestKnown& best_known, const std::vector<std::string>& gain_names) {
  WriteFileAtomically(HistoriesPath(runs_path), HistoriesCsv(runs));
  WriteFileAtomically(runs_path, RunsCsv(runs, best_known, gain_names));
}

std::vector<RunRecord> ReadRunsCsv(const std::string& path, std::vector<DamagedRow>* damaged,
                                   std::vector<std::string>* gain_names) {
  std::ifstream in(path);
  if (!in) return {};
  std::string line;
  if (!std::getline(in, line)) return {};
  const std::vector<std::string> header = Split(line, ',');
  const std::vector<size_t> key_at = ColumnsAt(header, KeyColumns(), path, "a runs.csv");
  const std::vector<size_t> run_at = ColumnsAt(header, RunColumns(), path, "a runs.csv");
  const auto find = [&](const char* name) {
    return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const size_t packed_gains = find(kPackedGains), packed_history = find(kPackedHistory);
  std::vector<size_t> gain_at;
  std::vector<std::string> names;
  for (size_t i = 0; i < header.size(); ++i)
    if (!IsFixedColumn(header[i])) {
      gain_at.push_back(i);
      names.push_back(header[i]);
    }
  if (packed_gains == header.size() && gain_at.empty())
    throw InputError(path, 1, "", "no gain columns (Kp, Ki, Kd, ...) in a runs.csv");
  if (gain_names) *gain_names = names;
  std::map<RunKey, HistoryRows> histories;
  if (packed_history == header.size()) histories = ReadHistories(HistoriesPath(path), damaged);
  std::vector<RunRecord> runs;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = Split(line, ',');
    std::string problem;
    if (cells.size() != header.size()) {
      problem =
          std::to_string(cells.size()) + " cells for " + std::to_string(header.size()) + " columns";
    } else {
      try {
        RunRecord r = ParseRunCells(cells, key_at, run_at);
        r.gains = packed_gains < header.size() ? ParsePackedGains(cells[packed_gains])
                                               : ParseGainCells(cells, gain_at, names);
        if (packed_history < header.size()) {
          r.history = ParsePackedHistory(cells[packed_history]);
        } else {
          const auto h = histories.find(r.key);
          if (h == histories.end())
            throw InvalidArgument("history: none in " + HistoriesPath(path));
          // Its run_seed cells are for joins (the row's run_seed is the one checked).
          if (!h->second.problem.empty()) throw InvalidArgument("history: " + h->second.problem);
          r.history = h->second.points;
        }
        CheckHistory(r);
        runs.push_back(std::move(r));
        continue;
      } catch (const std::exception& e) {
        problem = std::string("unreadable run: ") + e.what();
      }
    }
    if (!damaged) throw InputError(path, number, "", problem);
    damaged->push_back({number, problem});
  }
  return runs;
}

}  // namespace pzt::sweep

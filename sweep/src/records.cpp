#include "pzt/sweep/records.hpp"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "pzt/core/errors.hpp"
#include "pzt/io/parse.hpp"
#include "pzt/sweep/stats.hpp"

namespace pzt::sweep {

namespace {

const std::vector<std::string>& RawColumns() {
  static const std::vector<std::string> columns = {
      "tuner",       "index",       "seed",        "run_seed",    "best_cost", "gains",
      "evaluations", "wall_time_s", "termination", "native_code", "history"};
  return columns;
}

std::string TargetColumn(double eps) {
  char text[32];
  std::snprintf(text, sizeof text, "evals_to_eps_%.0e", eps);
  return text;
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

// A cell of a row, read whole; a damaged cell throws InvalidArgument naming the column.
double CellDouble(const std::string& text, const char* column) { return ToDouble(text, column); }

long CellLong(const std::string& text, const char* column, long min) {
  return static_cast<long>(ToInteger(text, column, min, std::numeric_limits<long>::max()));
}

std::string HistoryText(const std::vector<tune::HistoryPoint>& history) {
  std::string text;
  for (const auto& h : history)
    text += (text.empty() ? "" : " ") + std::to_string(h.evaluations) + ":" + Exact(h.best);
  return text;
}

std::vector<tune::HistoryPoint> ParseHistory(const std::string& text) {
  std::vector<tune::HistoryPoint> history;
  for (const std::string& item : Split(text, ' ')) {
    if (item.empty()) continue;
    const size_t colon = item.find(':');
    if (colon == std::string::npos)
      throw InvalidArgument("history: '" + Printable(item) + "' is not EVALS:BEST");
    history.push_back({CellLong(item.substr(0, colon), "history", 1),
                       CellDouble(item.substr(colon + 1), "history")});
  }
  return history;
}

std::string GainsText(const std::vector<double>& gains) {
  std::string text;
  for (double g : gains) text += (text.empty() ? "" : " ") + Exact(g);
  return text;
}

std::vector<double> ParseGains(const std::string& text) {
  std::vector<double> gains;
  for (const std::string& item : Split(text, ' '))
    if (!item.empty()) gains.push_back(CellDouble(item, "gains"));
  return gains;
}

RunRecord ParseRow(const std::vector<std::string>& cells, const std::vector<size_t>& at) {
  RunRecord r;
  r.key.tuner = cells[at[0]];
  r.key.index = ParseIndexKind(cells[at[1]]);
  r.key.seed = static_cast<int>(ToInteger(cells[at[2]], "seed", 1, INT32_MAX));
  if (const std::string problem = ParseUnsigned(cells[at[3]], &r.run_seed); !problem.empty())
    throw InvalidArgument("run_seed: " + problem);
  r.best_cost = CellDouble(cells[at[4]], "best_cost");
  r.gains = ParseGains(cells[at[5]]);
  if (r.gains.empty()) throw InvalidArgument("gains: empty");
  r.evaluations = CellLong(cells[at[6]], "evaluations", 0);
  r.wall_time_s = CellDouble(cells[at[7]], "wall_time_s");
  if (r.wall_time_s < 0) throw InvalidArgument("wall_time_s: negative");
  r.termination = cells[at[8]];
  if (r.termination.empty()) throw InvalidArgument("termination: empty");
  r.native_code = static_cast<int>(ToInteger(cells[at[9]], "native_code", INT32_MIN, INT32_MAX));
  r.history = ParseHistory(cells[at[10]]);
  // A row cut inside its last cell can still parse; the history must then fail to add up.
  for (size_t i = 1; i < r.history.size(); ++i)
    if (!(r.history[i].evaluations > r.history[i - 1].evaluations))
      throw InvalidArgument("history: evaluations do not increase");
  if (r.history.empty() || r.history.back().best != r.best_cost ||
      r.history.back().evaluations > r.evaluations)
    throw InvalidArgument("history: does not end at best_cost within the evaluations");
  return r;
}

}  // namespace

bool RunKey::operator<(const RunKey& o) const {
  if (tuner != o.tuner) return tuner < o.tuner;
  if (index != o.index) return index < o.index;
  return seed < o.seed;
}

bool RunKey::operator==(const RunKey& o) const {
  return tuner == o.tuner && index == o.index && seed == o.seed;
}

std::string RunKey::Label() const {
  return tuner + " " + IndexName(index) + " seed " + std::to_string(seed);
}

std::string SweepSettings::ToJsonText() const {
  nlohmann::json j;
  j["budget_evaluations"] = budget_evaluations;
  j["base_seed"] = base_seed;
  j["random_starts"] = random_starts;
  j["problem"] = problem.empty() ? nlohmann::json() : nlohmann::json::parse(problem);
  nlohmann::json best = nlohmann::json::object();
  for (const auto& [index, cost] : best_known) best[IndexName(index)] = cost;
  j["best_known"] = best;
  j["tuner_parameters"] =
      tuner_parameters.empty() ? nlohmann::json::object() : nlohmann::json::parse(tuner_parameters);
  return j.dump(2) + "\n";
}

SweepSettings SweepSettings::FromJsonText(const std::string& text, const std::string& file) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    SweepSettings s;
    s.budget_evaluations = j.at("budget_evaluations").get<long>();
    s.base_seed = j.at("base_seed").get<std::uint64_t>();
    s.random_starts = j.at("random_starts").get<bool>();
    s.problem = j.at("problem").is_null() ? "" : j.at("problem").dump();
    // Directories of older versions have none: their tuners ran with the defaults.
    s.tuner_parameters = j.value("tuner_parameters", nlohmann::json::object()).dump();
    // A named copy: items() of the temporary that value() returns would dangle in the loop.
    const nlohmann::json best_known = j.value("best_known", nlohmann::json::object());
    for (const auto& [index, cost] : best_known.items())
      s.best_known[ParseIndexKind(index)] = cost.get<double>();
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, 0, "", std::string("not a sweep.json: ") + e.what());
  }
}

void SweepSettings::RequireSame(const SweepSettings& o, const std::string& where) const {
  auto fail = [&](const std::string& field, const std::string& mine, const std::string& theirs) {
    throw InvalidArgument(where + " was swept with " + field + " = " + theirs + ", not " + mine +
                          "; sweeps with other settings do not mix");
  };
  if (budget_evaluations != o.budget_evaluations)
    fail("budget", std::to_string(budget_evaluations), std::to_string(o.budget_evaluations));
  if (base_seed != o.base_seed)
    fail("base seed", std::to_string(base_seed), std::to_string(o.base_seed));
  if (random_starts != o.random_starts)
    fail("random starts", random_starts ? "on" : "off", o.random_starts ? "on" : "off");
  // Compare the parsed descriptions, so that formatting does not matter.
  const auto parse = [](const std::string& s) {
    return s.empty() ? nlohmann::json() : nlohmann::json::parse(s);
  };
  if (parse(problem) != parse(o.problem))
    throw InvalidArgument(where +
                          " was swept on another objective (plant, loop, scenarios, "
                          "bounds: see its sweep.json); sweeps with other settings do not mix");
  if (best_known != o.best_known)
    throw InvalidArgument(where +
                          " was swept against other best-known costs (another suite "
                          "version?); sweeps with other settings do not mix");
  const nlohmann::json mine = parse(tuner_parameters), theirs = parse(o.tuner_parameters);
  if (mine.is_object() && theirs.is_object())
    for (const auto& [tuner, values] : mine.items())
      if (theirs.contains(tuner) && theirs.at(tuner) != values)
        fail(tuner + "'s hyperparameters", values.dump(), theirs.at(tuner).dump());
}

const std::vector<double>& TargetPrecisions() {
  static const std::vector<double> eps = {1e-1, 1e-2, 1e-3};
  return eps;
}

Targets ComputeTargets(const std::vector<RunRecord>& runs, const BestKnown& best_known) {
  std::map<IndexKind, double> best;
  for (const auto& r : runs) {
    auto it = best.find(r.key.index);
    if (it == best.end() || r.best_cost < it->second) best[r.key.index] = r.best_cost;
  }
  for (auto& [index, value] : best) {
    const auto known = best_known.find(index);
    if (known != best_known.end()) value = std::min(value, known->second);
  }
  Targets targets;
  for (const auto& [index, value] : best)
    for (double eps : TargetPrecisions()) targets[index].push_back(TargetValue(value, eps));
  return targets;
}

std::vector<RunRecord> Canonical(std::vector<RunRecord> runs) {
  std::sort(runs.begin(), runs.end(),
            [](const RunRecord& a, const RunRecord& b) { return a.key < b.key; });
  for (size_t i = 1; i < runs.size(); ++i)
    if (runs[i].key == runs[i - 1].key)
      throw InvalidArgument("run '" + runs[i].key.Label() +
                            "' is recorded twice (overlapping shards?)");
  return runs;
}

std::string RunsCsv(std::vector<RunRecord> runs, const BestKnown& best_known) {
  runs = Canonical(std::move(runs));
  const Targets targets = ComputeTargets(runs, best_known);
  std::ostringstream out;
  const auto& c = RawColumns();
  for (size_t i = 0; i + 1 < c.size(); ++i) out << c[i] << ",";
  for (double eps : TargetPrecisions()) out << TargetColumn(eps) << ",";
  out << c.back() << "\n";
  char wall[32];
  for (const auto& r : runs) {
    std::snprintf(wall, sizeof wall, "%.6g", r.wall_time_s);
    out << r.key.tuner << "," << IndexName(r.key.index) << "," << r.key.seed << "," << r.run_seed
        << "," << Exact(r.best_cost) << "," << GainsText(r.gains) << "," << r.evaluations << ","
        << wall << "," << r.termination << "," << r.native_code << ",";
    for (double target : targets.at(r.key.index)) {
      const long e = EvaluationsToReach(r.history, target);
      if (e >= 0) out << e;
      out << ",";
    }
    out << HistoryText(r.history) << "\n";
  }
  return out.str();
}

std::vector<RunRecord> ReadRunsCsv(const std::string& path, std::vector<DamagedRow>* damaged) {
  std::ifstream in(path);
  if (!in) return {};
  std::string line;
  if (!std::getline(in, line)) return {};
  const std::vector<std::string> header = Split(line, ',');
  std::vector<size_t> at;
  for (const std::string& name : RawColumns()) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw InputError(path, 1, name, "missing column of a runs.csv");
    at.push_back(static_cast<size_t>(it - header.begin()));
  }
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
        runs.push_back(ParseRow(cells, at));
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

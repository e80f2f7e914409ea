#include "pzt/sweep/suite.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "pzt/core/errors.hpp"
#include "pzt/sweep/stats.hpp"
#include "pzt/sweep/summary.hpp"

namespace pzt::sweep {

namespace fs = std::filesystem;

namespace {

const nlohmann::json& Field(const nlohmann::json& j, const std::string& key,
                            const std::string& file, const std::string& where) {
  if (!j.contains(key)) throw InputError(file, 0, where + key, "missing");
  return j.at(key);
}

template <typename T>
T Get(const nlohmann::json& j, const std::string& key, const std::string& file,
      const std::string& where) {
  try {
    return Field(j, key, file, where).get<T>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, 0, where + key, std::string("wrong type: ") + e.what());
  }
}

bool ValidName(const std::string& name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-';
  });
}

std::string Number(double v, const char* format) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char text[32];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

}  // namespace

Suite LoadSuite(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot read the suite file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, 0, "", std::string("not JSON: ") + e.what());
  }
  Suite s;
  s.file = path;
  s.name = Get<std::string>(j, "suite", path, "");
  s.version = Get<int>(j, "version", path, "");
  s.description = Get<std::string>(j, "description", path, "");
  s.tuners = Get<std::vector<std::string>>(j, "tuners", path, "");
  s.budget = Get<long>(j, "budget", path, "");
  s.seeds = Get<int>(j, "seeds", path, "");
  if (s.version < 1) throw InputError(path, 0, "version", "must be >= 1");
  if (s.budget < 1) throw InputError(path, 0, "budget", "must be >= 1");
  if (s.seeds < 1) throw InputError(path, 0, "seeds", "must be >= 1");
  const fs::path dir = fs::path(path).parent_path();
  const nlohmann::json& problems = Field(j, "problems", path, "");
  if (!problems.is_array() || problems.empty())
    throw InputError(path, 0, "problems", "must be a non-empty array");
  for (size_t i = 0; i < problems.size(); ++i) {
    const nlohmann::json& p = problems[i];
    const std::string where = "problems[" + std::to_string(i) + "].";
    SuiteProblem q;
    q.name = Get<std::string>(p, "name", path, where);
    if (!ValidName(q.name))
      throw InputError(path, 0, where + "name", "'" + q.name + "' is not [a-z0-9-]+");
    for (const auto& other : s.problems)
      if (other.name == q.name) throw InputError(path, 0, where + "name", "repeats " + q.name);
    q.hard = Get<std::string>(p, "hard", path, where);
    q.degenerate = p.value("degenerate", false);
    q.args = Get<std::vector<std::string>>(p, "args", path, where);
    for (size_t a = 0; a + 1 < q.args.size(); ++a)
      if ((q.args[a] == "--plant" || q.args[a] == "--model") &&
          fs::path(q.args[a + 1]).is_relative())
        q.args[a + 1] = (dir / q.args[a + 1]).string();
    try {
      q.index = ParseIndexKind(Get<std::string>(p, "index", path, where));
    } catch (const InvalidArgument& e) {
      throw InputError(path, 0, where + "index", e.what());
    }
    if (p.contains("best_known")) {
      const nlohmann::json& b = p.at("best_known");
      q.best_known = Get<double>(b, "cost", path, where + "best_known.");
      q.best_known_by = Get<std::string>(b, "found_by", path, where + "best_known.");
      if (b.contains("x"))
        q.best_known_x = Get<std::vector<double>>(b, "x", path, where + "best_known.");
      if (!std::isfinite(q.best_known))
        throw InputError(path, 0, where + "best_known.cost", "must be finite");
    }
    s.problems.push_back(std::move(q));
  }
  return s;
}

std::vector<std::string> SuiteFiles(const std::vector<std::string>& dirs) {
  std::map<std::string, std::string> by_name;
  for (const auto& d : dirs) {
    std::error_code error;
    if (!fs::is_directory(d, error)) continue;
    for (const auto& entry : fs::directory_iterator(d))
      if (entry.path().extension() == ".json")
        by_name.emplace(entry.path().stem().string(), entry.path().string());
  }
  std::vector<std::string> files;
  for (const auto& [name, file] : by_name) files.push_back(file);
  return files;
}

std::string FindSuiteFile(const std::string& name_or_path, const std::vector<std::string>& dirs) {
  if (fs::is_regular_file(name_or_path)) return name_or_path;
  for (const auto& file : SuiteFiles(dirs))
    if (fs::path(file).stem() == name_or_path) return file;
  std::string list;
  for (const auto& file : SuiteFiles(dirs))
    list += (list.empty() ? "" : ", ") + fs::path(file).stem().string();
  std::string where;
  for (const auto& d : dirs) where += (where.empty() ? "" : ", ") + d;
  throw InvalidArgument("--suite '" + name_or_path + "': no such suite file or name in " + where +
                        "; suites: " + (list.empty() ? "(none)" : list));
}

std::string SuiteReportMarkdown(const Suite& suite, const std::vector<std::vector<RunRecord>>& runs,
                                const std::vector<size_t>& dimensions, long budget) {
  std::ostringstream md;
  md << "# Suite " << suite.name << " v" << suite.version << "\n\n"
     << suite.description << "\n\nBudget " << budget
     << " evaluations per run. Targets: best known (or best run, if lower) x (1 + eps). "
        "Per problem: its directory holds runs.csv, summary.csv, report.md and the plots.\n\n"
     << "| problem | dim | index | best known | best of these runs | what makes it hard |\n"
     << "|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < suite.problems.size(); ++i) {
    const SuiteProblem& p = suite.problems[i];
    double best = std::numeric_limits<double>::infinity();
    std::string by;
    for (const auto& r : runs[i])
      if (r.best_cost < best) {
        best = r.best_cost;
        by = r.key.tuner + " seed " + std::to_string(r.key.seed);
      }
    md << "| " << p.name << (p.degenerate ? " (degenerate)" : "") << " | " << dimensions[i] << " | "
       << IndexName(p.index) << " | " << Number(p.best_known, "%.8g") << " | "
       << Number(best, "%.8g") << (by.empty() ? "" : " (" + by + ")") << " | " << p.hard << " |\n";
  }
  md << "\n| problem | tuner | median cost | median gap to best known | success 1e-1 | "
        "success 1e-2 | success 1e-3 | ERT 1e-2 | median evals |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < suite.problems.size(); ++i) {
    const SuiteProblem& p = suite.problems[i];
    BestKnown known;
    if (!std::isnan(p.best_known)) known[p.index] = p.best_known;
    const auto groups = GroupRuns(runs[i]);
    for (const SummaryRow& row : Summarize(runs[i], known)) {
      std::vector<double> gaps;
      const double reference = std::isnan(p.best_known) ? row.median_cost : p.best_known;
      for (const RunRecord* r : groups.at({row.tuner, row.index}))
        gaps.push_back((r->best_cost - reference) / std::max(std::fabs(reference), 1e-300));
      const double median_gap = Quantile(gaps, 0.5);
      md << "| " << p.name << " | " << row.tuner << " | " << Number(row.median_cost, "%.6g")
         << " | " << (std::isnan(p.best_known) ? "-" : Number(100.0 * median_gap, "%.3g") + " %")
         << " |";
      for (double s : row.success_rate) md << " " << Number(100.0 * s, "%.0f") << "% |";
      const double ert = row.ert_evaluations.at(1);
      md << " " << (std::isinf(ert) ? "-" : Number(ert, "%.0f")) << " | "
         << Number(row.median_evaluations, "%.0f") << " |\n";
    }
  }
  return md.str();
}

}  // namespace pzt::sweep

#include "pzt/sweep/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <random>
#include <set>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/core/table.hpp"
#include "pzt/sweep/summary.hpp"
#include "pzt/tune/tuner.hpp"

namespace pzt::sweep {

namespace fs = std::filesystem;

namespace {

constexpr const char* kRunsFile = "runs.csv";
constexpr const char* kSettingsFile = "sweep.json";

// splitmix64's finaliser: spreads FNV's weak low bits over the whole word.
std::uint64_t Mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// dir's sweep.json into *settings; false when the directory has none yet.
bool ReadSettings(const fs::path& dir, SweepSettings* settings) {
  const fs::path file = dir / kSettingsFile;
  if (!fs::exists(file)) return false;
  *settings = SweepSettings::FromJsonText(ReadText(file), file.string());
  return true;
}

std::string Duration(double s) {
  char text[32];
  const long total = static_cast<long>(s + 0.5);
  if (total >= 3600)
    std::snprintf(text, sizeof text, "%ldh%02ldm", total / 3600, (total / 60) % 60);
  else
    std::snprintf(text, sizeof text, "%ldm%02lds", total / 60, total % 60);
  return text;
}

RunRecord RunOne(const RunKey& key, const tune::Problem& problem, const SweepOptions& o) {
  const auto tuner = tune::CreateTuner(key.tuner);
  tune::TuneOptions t;
  t.seed = RunSeed(key, o.settings.base_seed);
  t.max_evaluations = o.settings.budget_evaluations;
  t.threads = o.threads;
  if (!tuner->is_global() && o.settings.random_starts)
    t.initial_point = RandomStart(problem.bounds(), t.seed);
  const tune::TuneResult r = tune::Minimize(*tuner, problem, t);
  RunRecord record;
  record.key = key;
  record.run_seed = t.seed;
  record.best_cost = r.value;
  record.gains = r.x;
  record.evaluations = r.evaluations;
  record.wall_time_s = r.wall_time_s;
  record.termination = tune::TerminationName(r.termination);
  record.native_code = r.native_code;
  record.history = r.history;
  return record;
}

class Progress {
 public:
  Progress(std::ostream* out, int total, int skipped)
      : out_(out), total_(total), skipped_(skipped), start_(std::chrono::steady_clock::now()) {}
  void Report(const RunRecord& r, int ran) {
    if (!out_) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const int left = total_ - skipped_ - ran;
    char cost[32];
    std::snprintf(cost, sizeof cost, "%.6g", r.best_cost);
    *out_ << "pzt bench: " << skipped_ + ran << "/" << total_ << " runs done, " << left
          << " left, ~" << Duration(elapsed / ran * left) << " left (" << r.key.Label() << ": cost "
          << cost << ", " << r.evaluations << " evaluations)" << std::endl;
  }

 private:
  std::ostream* out_;
  int total_, skipped_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

Shard Shard::Parse(const std::string& text) {
  Shard s;
  char rest = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &s.index, &s.count, &rest) != 2)
    throw InvalidArgument("--shard '" + text + "' is not K/N, e.g. 2/8");
  s.Validate();
  return s;
}

void Shard::Validate() const {
  if (count < 1) ThrowViolation("--shard N", count, "N >= 1");
  if (index < 1 || index > count)
    ThrowViolation("--shard K", index, "1 <= K <= N = " + std::to_string(count));
}

void SweepOptions::Validate() const {
  if (tuners.empty()) throw InvalidArgument("SweepOptions::tuners is empty; give --tuners");
  if (indices.empty()) throw InvalidArgument("SweepOptions::indices is empty; give --indices");
  if (std::set<std::string>(tuners.begin(), tuners.end()).size() != tuners.size())
    throw InvalidArgument("SweepOptions::tuners lists a tuner twice");
  if (std::set<IndexKind>(indices.begin(), indices.end()).size() != indices.size())
    throw InvalidArgument("SweepOptions::indices lists an index twice");
  for (const auto& name : tuners) tune::CreateTuner(name);  // unknown names list the valid ones
  if (seeds < 1) ThrowViolation("SweepOptions::seeds", seeds, "seeds >= 1");
  if (threads < 1) ThrowViolation("SweepOptions::threads", threads, "threads >= 1");
  if (settings.budget_evaluations < 1)
    ThrowViolation("SweepOptions::budget_evaluations", settings.budget_evaluations,
                   "budget_evaluations >= 1");
  shard.Validate();
}

std::vector<RunKey> Plan(const SweepOptions& o) {
  std::vector<RunKey> plan;
  for (const auto& tuner : o.tuners)
    for (IndexKind index : o.indices)
      for (int seed = 1; seed <= o.seeds; ++seed) plan.push_back({tuner, index, seed});
  std::sort(plan.begin(), plan.end());
  return plan;
}

std::vector<RunKey> ShardPlan(const SweepOptions& o) {
  const std::vector<RunKey> plan = Plan(o);
  std::vector<RunKey> mine;
  for (size_t i = 0; i < plan.size(); ++i)
    if (o.shard.Owns(i)) mine.push_back(plan[i]);
  return mine;
}

std::uint64_t RunSeed(const RunKey& key, std::uint64_t base_seed) {
  // FNV-1a over the key's text: std::hash differs between standard libraries.
  const std::string text = key.tuner + '\0' + IndexName(key.index) + '\0' +
                           std::to_string(key.seed) + '\0' + std::to_string(base_seed);
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ULL;
  return Mix(h);
}

std::vector<double> RandomStart(const tune::Bounds& bounds, std::uint64_t run_seed) {
  // Bits to [0, 1) by hand: std::uniform_real_distribution differs between standard libraries.
  std::mt19937_64 rng(Mix(run_seed ^ 0x5374617274ULL));
  std::vector<double> x;
  for (size_t i = 0; i < bounds.size(); ++i) {
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
    x.push_back(bounds.lower[i] + u * (bounds.upper[i] - bounds.lower[i]));
  }
  return x;
}

SweepOutcome RunSweep(const std::string& dir_text, const SweepOptions& o,
                      const ProblemFactory& make_problem) {
  o.Validate();
  const fs::path dir(dir_text);
  fs::create_directories(dir);
  SweepSettings recorded;
  if (ReadSettings(dir, &recorded)) o.settings.RequireSame(recorded, dir_text);
  WriteFileAtomically((dir / kSettingsFile).string(), o.settings.ToJsonText());

  SweepOutcome outcome;
  outcome.runs = Canonical(ReadRunsCsv((dir / kRunsFile).string()));
  std::set<RunKey> done;
  for (const auto& r : outcome.runs) done.insert(r.key);
  std::vector<RunKey> todo;
  for (const auto& key : ShardPlan(o)) {
    if (done.count(key))
      ++outcome.skipped;
    else
      todo.push_back(key);
  }

  std::map<IndexKind, std::unique_ptr<tune::Problem>> problems;
  Progress progress(o.progress, static_cast<int>(todo.size()) + outcome.skipped, outcome.skipped);
  for (const RunKey& key : todo) {
    auto& problem = problems[key.index];
    if (!problem) problem = make_problem(key.index);
    outcome.runs.push_back(RunOne(key, *problem, o));
    WriteFileAtomically((dir / kRunsFile).string(), RunsCsv(outcome.runs));
    progress.Report(outcome.runs.back(), ++outcome.ran);
  }
  outcome.runs = Canonical(std::move(outcome.runs));
  if (todo.empty()) WriteFileAtomically((dir / kRunsFile).string(), RunsCsv(outcome.runs));
  return outcome;
}

std::vector<RunRecord> MergeSweeps(const std::vector<std::string>& dirs, const std::string& out_dir,
                                   SweepSettings* settings) {
  if (dirs.empty()) throw InvalidArgument("merge needs at least one sweep directory");
  std::vector<RunRecord> runs;
  for (size_t i = 0; i < dirs.size(); ++i) {
    SweepSettings s;
    if (!ReadSettings(dirs[i], &s))
      throw InvalidArgument(dirs[i] + " holds no sweep.json: not a 'pzt bench' directory");
    if (i == 0)
      *settings = s;
    else
      settings->RequireSame(s, dirs[i]);
    for (auto& r : ReadRunsCsv((fs::path(dirs[i]) / kRunsFile).string())) runs.push_back(r);
  }
  runs = Canonical(std::move(runs));
  fs::create_directories(out_dir);
  WriteFileAtomically((fs::path(out_dir) / kSettingsFile).string(), settings->ToJsonText());
  WriteFileAtomically((fs::path(out_dir) / kRunsFile).string(), RunsCsv(runs));
  return runs;
}

void WriteResults(const std::string& dir, const std::vector<RunRecord>& runs,
                  const SweepSettings& settings, const std::vector<std::string>& plot_files) {
  const fs::path d(dir);
  WriteFileAtomically((d / "summary.csv").string(), SummaryCsv(Summarize(runs)));
  WriteFileAtomically((d / "report.md").string(), ReportMarkdown(runs, settings, plot_files));
}

}  // namespace pzt::sweep

#include "pzt/sweep/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <ostream>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "pzt/core/errors.hpp"
#include "pzt/io/parse.hpp"
#include "pzt/io/table.hpp"
#include "pzt/sweep/summary.hpp"
#include "pzt/tune/tuner.hpp"
#include "runs_file.hpp"

namespace pzt::sweep {

namespace fs = std::filesystem;

namespace {

constexpr const char* kRunsFile = "runs.csv";
constexpr const char* kSettingsFile = "sweep.json";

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
  const auto tuner =
      tune::CreateTuner(key.tuner, TunerParameters(o, key.tuner), o.settings.budget_evaluations);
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

namespace {

// What sweep.json says about the sweep a directory belongs to, beside its settings.
struct Identity {
  std::string sweep_id;
  std::vector<std::string> tuners;
  std::vector<IndexKind> indices;
  int seeds = 0;
  Shard shard;
  SweepOptions AsOptions(const SweepSettings& settings) const {
    SweepOptions o;
    o.tuners = tuners;
    o.indices = indices;
    o.seeds = seeds;
    o.shard = shard;
    o.settings = settings;
    return o;
  }
};

std::string SweepJsonText(const SweepOptions& o) {
  nlohmann::json j = nlohmann::json::parse(o.settings.ToJsonText());
  std::vector<std::string> indices;
  for (IndexKind k : o.indices) indices.push_back(IndexName(k));
  j["sweep"] = {{"sweep_id", SweepId(o)},
                {"tuners", o.tuners},
                {"indices", indices},
                {"seeds", o.seeds},
                {"shard", std::to_string(o.shard.index) + "/" + std::to_string(o.shard.count)}};
  return j.dump(2) + "\n";
}

Identity ReadIdentity(const fs::path& dir) {
  const fs::path file = dir / kSettingsFile;
  try {
    const nlohmann::json j = nlohmann::json::parse(ReadText(file)).at("sweep");
    Identity id;
    id.sweep_id = j.at("sweep_id").get<std::string>();
    id.tuners = j.at("tuners").get<std::vector<std::string>>();
    for (const auto& name : j.at("indices").get<std::vector<std::string>>())
      id.indices.push_back(ParseIndexKind(name));
    id.seeds = j.at("seeds").get<int>();
    id.shard = Shard::Parse(j.at("shard").get<std::string>());
    return id;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file.string(), 0, "sweep",
                     std::string("no readable sweep identity (written by a pzt without sweep "
                                 "ids? rerun the shard): ") +
                         e.what());
  }
}

// Worker side of --jobs: hands out the runs in plan order, skipping runs whose tuner may not
// overlap with one already running.
class RunQueue {
 public:
  explicit RunQueue(std::vector<RunKey> todo) : todo_(std::move(todo)) {}
  // The next run for a worker; false when none is left (or after Abort).
  bool Next(RunKey* key) {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      if (todo_.empty()) return false;
      for (auto it = todo_.begin(); it != todo_.end(); ++it) {
        const std::string family = Exclusive(it->tuner);
        if (!family.empty() && busy_.count(family)) continue;
        if (!family.empty()) busy_.insert(family);
        *key = *it;
        todo_.erase(it);
        return true;
      }
      changed_.wait(lock);
    }
  }
  void Done(const RunKey& key) {
    std::lock_guard<std::mutex> lock(mutex_);
    busy_.erase(Exclusive(key.tuner));
    changed_.notify_all();
  }
  void Abort() {
    std::lock_guard<std::mutex> lock(mutex_);
    todo_.clear();
    changed_.notify_all();
  }

 private:
  // The registry family of a tuner whose runs must not overlap, or "".
  static std::string Exclusive(const std::string& tuner) {
    const tune::TunerInfo& info = tune::FindTuner(tuner);
    return info.concurrent_runs ? "" : info.name;
  }
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<RunKey> todo_;
  std::set<std::string> busy_;
};

}  // namespace

SweepOutcome RunSweep(const std::string& dir_text, const SweepOptions& options,
                      const ProblemFactory& make_problem) {
  options.Validate();
  SweepOptions o = options;
  o.settings.tuner_parameters = TunerParametersJson(o);
  const fs::path dir(dir_text);
  CreateOutputDirectory(dir_text, "--out");
  // Made up front, on this thread: the factory need not be thread-safe. Every index of the
  // sweep, for the bounds the kept rows are checked against.
  std::map<IndexKind, std::unique_ptr<tune::Problem>> problems;
  bool all_thread_safe = true;
  for (IndexKind index : o.indices) {
    problems[index] = make_problem(index);
    all_thread_safe = all_thread_safe && problems[index]->thread_safe();
  }
  const std::string runs_file = (dir / kRunsFile).string();
  // runs.csv's gain columns (one problem per directory: every index has the same point).
  const std::vector<std::string> gain_names = problems.begin()->second->parameter_names();
  SweepOutcome outcome;
  outcome.settings = o.settings;
  std::vector<RunRecord> others;  // valid rows of runs outside this sweep: kept in runs.csv
  {
    DirectoryLock lock(dir_text);
    SweepSettings recorded;
    if (ReadSettings(dir, &recorded)) o.settings.RequireSame(recorded, dir_text);
    WriteFileAtomically((dir / kSettingsFile).string(), SweepJsonText(o));
    DirectoryRuns kept = ReadCheckedRuns(runs_file, o, problems, /*reevaluate=*/true);
    outcome.runs = std::move(kept.ours);
    others = std::move(kept.others);
    outcome.damaged = std::move(kept.damaged);
    // Damaged rows leave the file at once: a later reread (which does not reevaluate) must not
    // take one back as recorded.
    if (!outcome.damaged.empty()) {
      std::vector<RunRecord> all = outcome.runs;
      all.insert(all.end(), others.begin(), others.end());
      WriteRunsFiles(runs_file, Canonical(std::move(all)), o.settings.best_known, gain_names);
    }
  }
  for (const DamagedRow& d : outcome.damaged)
    if (o.progress)
      *o.progress << "pzt bench: warning: " << runs_file
                  << (d.line > 0 ? ":" + std::to_string(d.line) : std::string())
                  << ": damaged row dropped, its run is redone: " << d.problem << std::endl;
  std::set<RunKey> done;
  for (const auto& r : outcome.runs) done.insert(r.key);
  std::vector<RunKey> todo;
  for (const auto& key : ShardPlan(o)) {
    if (done.count(key))
      ++outcome.skipped;
    else
      todo.push_back(key);
  }

  Progress progress(o.progress, static_cast<int>(todo.size()) + outcome.skipped, outcome.skipped);
  RunQueue queue(todo);
  std::mutex record_mutex;
  std::exception_ptr error;
  // Under both locks: the directory's rows as now recorded (another pzt bench may have added
  // some), with `record` added unless it is there already; rewritten in one piece.
  const auto record_locked = [&](const RunRecord* record) {
    DirectoryLock lock(dir_text);
    DirectoryRuns now = ReadCheckedRuns(runs_file, o, problems);
    std::map<RunKey, RunRecord> merged;
    for (RunRecord& r : outcome.runs) merged[r.key] = std::move(r);
    for (RunRecord& r : now.ours) merged[r.key] = std::move(r);
    if (record && !merged.count(record->key)) merged[record->key] = *record;
    outcome.runs.clear();
    for (auto& entry : merged) outcome.runs.push_back(std::move(entry.second));
    std::vector<RunRecord> all = outcome.runs;
    for (RunRecord& r : now.others) all.push_back(std::move(r));
    WriteRunsFiles(runs_file, Canonical(std::move(all)), o.settings.best_known, gain_names);
  };
  const auto recorded_elsewhere = [&](const RunKey& key) {
    DirectoryLock lock(dir_text);
    for (const RunRecord& r : ReadCheckedRuns(runs_file, o, problems).ours)
      if (r.key == key) return true;
    return false;
  };
  auto work = [&] {
    RunKey key;
    while (queue.Next(&key)) {
      try {
        {
          std::lock_guard<std::mutex> lock(record_mutex);
          if (recorded_elsewhere(key)) {  // another pzt bench into this directory made it
            queue.Done(key);
            continue;
          }
        }
        RunRecord record = RunOne(key, *problems.at(key.index), o);
        queue.Done(key);
        std::lock_guard<std::mutex> lock(record_mutex);
        record_locked(&record);
        progress.Report(record, ++outcome.ran);
      } catch (...) {
        queue.Done(key);
        queue.Abort();
        std::lock_guard<std::mutex> lock(record_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  const size_t workers = std::min(todo.size(), static_cast<size_t>(all_thread_safe ? o.jobs : 1));
  std::vector<std::thread> pool;
  for (size_t w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  if (todo.empty() || outcome.ran == 0) record_locked(nullptr);  // drops the damaged rows
  outcome.runs = Canonical(std::move(outcome.runs));
  return outcome;
}

std::vector<RunRecord> MergeSweeps(const std::vector<std::string>& dirs, const std::string& out_dir,
                                   SweepSettings* settings) {
  if (dirs.empty()) throw InvalidArgument("merge needs at least one sweep directory");
  std::vector<RunRecord> runs;
  std::vector<std::string> gain_names;  // the first shard's
  Identity first;
  std::map<int, std::string> shard_dirs;  // shard index -> directory
  for (size_t i = 0; i < dirs.size(); ++i) {
    SweepSettings s;
    if (!ReadSettings(dirs[i], &s))
      throw InvalidArgument(dirs[i] + " holds no sweep.json: not a 'pzt bench' directory");
    const Identity id = ReadIdentity(dirs[i]);
    const std::string shard_text =
        std::to_string(id.shard.index) + "/" + std::to_string(id.shard.count);
    if (i == 0) {
      *settings = s;
      first = id;
    } else {
      settings->RequireSame(s, dirs[i]);
      if (id.sweep_id != first.sweep_id)
        throw InvalidArgument(dirs[i] + " is a shard of sweep " + id.sweep_id + ", " + dirs[0] +
                              " of sweep " + first.sweep_id +
                              " (other tuners, indices or seeds): shards of different sweeps "
                              "do not merge");
      if (id.shard.count != first.shard.count)
        throw InvalidArgument(dirs[i] + " is shard " + shard_text + ", " + dirs[0] + " one of " +
                              std::to_string(first.shard.count) +
                              ": shards of different splits do not merge");
    }
    if (shard_dirs.count(id.shard.index))
      throw InvalidArgument("shard " + shard_text + " given twice: " + shard_dirs[id.shard.index] +
                            " and " + dirs[i]);
    shard_dirs[id.shard.index] = dirs[i];
    // The directory must hold exactly its shard's runs.
    const std::vector<RunRecord> mine = Canonical(ReadRunsCsv(
        (fs::path(dirs[i]) / kRunsFile).string(), nullptr, i == 0 ? &gain_names : nullptr));
    std::set<RunKey> have;
    for (const auto& r : mine) {
      if (const std::string problem = RowProblem(r, id.AsOptions(s), nullptr); !problem.empty())
        throw InvalidArgument((fs::path(dirs[i]) / kRunsFile).string() + ": run '" + r.key.Label() +
                              "': " + problem +
                              "; rerun the shard's command, which redoes it, then merge");
      have.insert(r.key);
    }
    std::vector<RunKey> missing;
    std::set<RunKey> planned;
    for (const RunKey& key : ShardPlan(id.AsOptions(s))) {
      planned.insert(key);
      if (!have.count(key)) missing.push_back(key);
    }
    if (!missing.empty())
      throw InvalidArgument(dirs[i] + " (shard " + shard_text + ") lacks " +
                            std::to_string(missing.size()) + " of its runs, e.g. '" +
                            missing.front().Label() +
                            "': rerun its command to complete it, then merge");
    for (const auto& r : mine)
      if (!planned.count(r.key))
        throw InvalidArgument(dirs[i] + " (shard " + shard_text + ") holds run '" + r.key.Label() +
                              "', which is not in its shard of the sweep");
    runs.insert(runs.end(), mine.begin(), mine.end());
  }
  std::string absent;
  for (int k = 1; k <= first.shard.count; ++k)
    if (!shard_dirs.count(k))
      absent += (absent.empty() ? "" : ", ") + std::to_string(k) + "/" +
                std::to_string(first.shard.count);
  if (!absent.empty())
    throw InvalidArgument("sweep " + first.sweep_id + " is missing shard(s) " + absent +
                          "; merge all of its shards");
  runs = Canonical(std::move(runs));
  CreateOutputDirectory(out_dir, "--out");
  Identity whole = first;
  whole.shard = Shard{};
  WriteFileAtomically((fs::path(out_dir) / kSettingsFile).string(),
                      SweepJsonText(whole.AsOptions(*settings)));
  WriteRunsFiles((fs::path(out_dir) / kRunsFile).string(), runs, settings->best_known, gain_names);
  return runs;
}

void WriteResults(const std::string& dir, const std::vector<RunRecord>& runs,
                  const SweepSettings& settings, const std::vector<std::string>& plot_files) {
  const fs::path d(dir);
  WriteFileAtomically((d / "summary.csv").string(),
                      SummaryCsv(Summarize(runs, settings.best_known)));
  WriteFileAtomically((d / "report.md").string(), ReportMarkdown(runs, settings, plot_files));
}

}  // namespace pzt::sweep

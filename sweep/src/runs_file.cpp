// The runs.csv of a sweep directory as several processes share it (runs_file.hpp).

#include "runs_file.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/tune/objective.hpp"

#include "pzt/sweep/plan.hpp"
#include "pzt/tune/tuner.hpp"

namespace pzt::sweep {

namespace {

bool KnownTermination(const std::string& name) {
  for (tune::Termination t :
       {tune::Termination::kBudget, tune::Termination::kTimeLimit, tune::Termination::kTarget,
        tune::Termination::kConverged, tune::Termination::kIterations,
        tune::Termination::kCallbackStop, tune::Termination::kFailure})
    if (tune::TerminationName(t) == name) return true;
  return false;
}

bool RegisteredTuner(const std::string& name) {
  try {
    tune::FindTuner(name);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

std::string Text(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

}  // namespace

namespace {

// The cost a run records for its gains: the problem's value, penalised, with non-finite values
// replaced, as the tuners' shared wrapper forms it (tune/src/objective.cpp).
double RecordedCost(const tune::Problem& problem, const std::vector<double>& x) {
  const auto finite = [](double v) { return std::isfinite(v) ? v : tune::kNonFinitePenalty; };
  std::vector<double> g(static_cast<size_t>(problem.constraint_count()), 0.0);
  tune::EvaluationRequest request;
  if (!g.empty()) request.constraints = g.data();
  const double f = finite(problem.Evaluate(x, request));
  for (double& v : g) v = finite(v);
  return finite(problem.Penalised(f, g.data(), x));
}

}  // namespace

std::string RowProblem(const RunRecord& r, const SweepOptions& o, const tune::Problem* problem,
                       bool reevaluate) {
  if (!RegisteredTuner(r.key.tuner)) return "tuner '" + r.key.tuner + "' is not a pzt tuner";
  if (r.key.seed < 1) return "seed " + std::to_string(r.key.seed) + " is not >= 1";
  if (r.run_seed != RunSeed(r.key, o.settings.base_seed))
    return "run_seed " + std::to_string(r.run_seed) + " is not the seed of this run (" +
           std::to_string(RunSeed(r.key, o.settings.base_seed)) + ")";
  if (r.evaluations < 1 || r.evaluations > o.settings.budget_evaluations)
    return "evaluations " + std::to_string(r.evaluations) + " outside 1.." +
           std::to_string(o.settings.budget_evaluations) + " (the budget)";
  if (!KnownTermination(r.termination)) return "termination '" + r.termination + "' is unknown";
  if (r.termination == "budget" && r.evaluations != o.settings.budget_evaluations)
    return "termination 'budget' with " + std::to_string(r.evaluations) + " of " +
           std::to_string(o.settings.budget_evaluations) + " evaluations";
  if (!r.history.empty()) {
    if (r.history.back().best != r.best_cost)
      return "best_cost " + Text(r.best_cost) + " is not the history's last best " +
             Text(r.history.back().best);
    for (size_t i = 0; i < r.history.size(); ++i)
      if (r.history[i].evaluations < 1 || r.history[i].evaluations > r.evaluations ||
          (i > 0 && (r.history[i].evaluations < r.history[i - 1].evaluations ||
                     r.history[i].best > r.history[i - 1].best)))
        return "history point " + std::to_string(i + 1) +
               " does not improve on the one before within the run's evaluations";
  }
  if (problem) {
    const tune::Bounds& b = problem->bounds();
    if (r.gains.size() != problem->dimension())
      return "gains has " + std::to_string(r.gains.size()) + " values; the problem has " +
             std::to_string(problem->dimension());
    for (size_t i = 0; i < r.gains.size(); ++i)
      if (!(r.gains[i] >= b.lower[i] && r.gains[i] <= b.upper[i]))
        return "gain " + std::to_string(i + 1) + " = " + Text(r.gains[i]) + " is outside [" +
               Text(b.lower[i]) + ", " + Text(b.upper[i]) + "]";
    if (reevaluate) {
      const double cost = RecordedCost(*problem, r.gains);
      if (!(std::fabs(cost - r.best_cost) <= 1e-9 * std::max(1.0, std::fabs(cost))))
        return "best_cost " + Text(r.best_cost) + " is not the cost of its gains (" + Text(cost) +
               "): a gains or cost cell was changed";
    }
  }
  return "";
}

bool InSummary(const RunKey& key, const SweepOptions& o) {
  const bool swept = std::find(o.tuners.begin(), o.tuners.end(), key.tuner) != o.tuners.end() &&
                     std::find(o.indices.begin(), o.indices.end(), key.index) != o.indices.end();
  return !swept || key.seed <= o.seeds;
}

DirectoryRuns ReadCheckedRuns(const std::string& file, const SweepOptions& o,
                              const std::map<IndexKind, std::unique_ptr<tune::Problem>>& problems,
                              bool reevaluate) {
  DirectoryRuns d;
  for (RunRecord& r : Canonical(ReadRunsCsv(file, &d.damaged))) {
    const auto it = problems.find(r.key.index);
    const std::string problem =
        RowProblem(r, o, it != problems.end() ? it->second.get() : nullptr, reevaluate);
    if (!problem.empty())
      d.damaged.push_back({0, "run '" + r.key.Label() + "': " + problem});
    else
      (InSummary(r.key, o) ? d.ours : d.others).push_back(std::move(r));
  }
  return d;
}

DirectoryLock::DirectoryLock(const std::string& dir) {
  const std::string path = dir + "/.pzt-bench.lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd_ < 0)
    throw InputError(path, 0, "",
                     std::string("cannot open the directory's lock: ") + std::strerror(errno));
  while (::flock(fd_, LOCK_EX) != 0)
    if (errno != EINTR) {
      ::close(fd_);
      throw InputError(path, 0, "", std::string("cannot lock: ") + std::strerror(errno));
    }
}

DirectoryLock::~DirectoryLock() {
  ::flock(fd_, LOCK_UN);
  ::close(fd_);
}

}  // namespace pzt::sweep

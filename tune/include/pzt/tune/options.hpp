#pragma once
// What every tuner shares: the common options, the termination type and the result
// (Ceres-style summary: an enum, a message whose default means something, a brief report).

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace pzt::tune {

struct TuneOptions {
  std::uint64_t seed = 1;  // every random draw of a run derives from it
  // Evaluations of the objective allowed. A gradient counts as one evaluation when exact and
  // as 2 n + 1 when taken by central differences, so budgets compare tuners fairly.
  long max_evaluations = 1000;
  double time_limit_s = std::numeric_limits<double>::infinity();  // wall clock [s]
  // Stop as soon as the best value is <= target.
  double target = -std::numeric_limits<double>::infinity();
  // Threads for batch evaluation (population tuners). Results do not depend on it.
  int threads = 1;
  // Start of local tuners, inside the bounds; empty = centre of the bounds.
  std::vector<double> initial_point;
  // Tuners whose decisions only compare a value with a bound (PSO: is it below the particle's
  // best?) let a problem that can (Problem::can_abandon) stop an evaluation once its running
  // cost passes the bound. The decisions, the best point and the history are exactly those
  // of full evaluations; only abandoned values are lower bounds. Off: every value is full.
  bool early_abandonment = true;
  void Validate(size_t dimension) const;
};

enum class Termination {
  kNotRun,
  kBudget,        // max_evaluations used
  kTimeLimit,     // time_limit_s reached
  kTarget,        // best value <= target
  kConverged,     // the tuner's own tolerance met
  kIterations,    // the tuner's own iteration or generation count completed
  kCallbackStop,  // a callback asked to stop (early stopping, user interrupt)
  kFailure,       // the solver gave up (round-off, restoration failure, invalid problem)
};
std::string TerminationName(Termination t);  // "budget", "time-limit", ...

struct HistoryPoint {
  long evaluations = 0;  // evaluations made when the best improved
  double best = 0.0;
};

struct TuneResult {
  std::vector<double> x;  // best point evaluated (penalised form), whatever the tuner reports
  double value = std::numeric_limits<double>::infinity();
  long evaluations = 0;
  long gradient_evaluations = 0;
  long non_finite_evaluations = 0;  // replaced by kNonFinitePenalty
  long abandoned_evaluations = 0;   // stopped early (TuneOptions::early_abandonment)
  double wall_time_s = 0.0;
  Termination termination = Termination::kNotRun;
  int native_code = 0;  // the solver's own return code (NLopt, Ipopt), 0 for ours
  std::string message = "Minimize() was not called.";
  std::vector<HistoryPoint> history;  // one point per improvement of the best value
  std::string BriefReport() const;
};

}  // namespace pzt::tune

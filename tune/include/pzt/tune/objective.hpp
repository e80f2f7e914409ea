#pragma once
// The one wrapper between the tuners and a problem. It alone counts evaluations, replaces
// non-finite values by a finite penalty, keeps the best point and its history, enforces the
// budget, the time limit and the target, runs the callbacks, and evaluates the candidates of
// one iteration on several threads. No tuner counts for itself, so comparisons between tuners
// are fair by construction.

#include <chrono>
#include <exception>
#include <vector>

#include "pzt/tune/callbacks.hpp"
#include "pzt/tune/options.hpp"
#include "pzt/tune/problem.hpp"

namespace pzt::tune {

// Value given to an evaluation that returned NaN or infinity (gradients become 0). Far above
// any cost of a real loop (the PID problem's own penalties stay below 1e12), finite so that
// every tuner's arithmetic stays finite.
constexpr double kNonFinitePenalty = 1e30;

// Thrown by the wrapper when asked to evaluate after a stop condition was met. Bridges to
// C solvers translate it into their "forced stop"; it never reaches a user.
struct StopRequested {};

class Objective {
 public:
  Objective(const Problem& problem, const TuneOptions& options,
            const std::vector<Callback*>& callbacks);

  const Problem& problem() const { return problem_; }
  const Bounds& bounds() const { return problem_.bounds(); }
  size_t dimension() const { return problem_.dimension(); }

  // Penalised value at x (clamped into the bounds). Throws StopRequested when stopped.
  double Value(const std::vector<double>& x);
  // Value and gradient: exact if the problem has one, else central differences (one-sided
  // at a bound), counted as 2 n + 1 evaluations.
  double ValueAndGradient(const std::vector<double>& x, std::vector<double>* gradient);
  // Bare objective with the constraints g(x) <= 0 apart (problem().constraint_count() of
  // them), each with its gradient row when jacobian is given. Needs exact gradients for the
  // Jacobian; counted as one evaluation.
  double ConstrainedValue(const std::vector<double>& x, std::vector<double>* gradient,
                          std::vector<double>* constraints, std::vector<double>* jacobian);

  // Values of the candidates in flat (count x dimension, row-major). Evaluates the first
  // min(count, remaining()) on up to options.threads threads; the rest stay unevaluated at
  // +infinity. Bookkeeping and callbacks run afterwards in candidate order, so the result and
  // the history do not depend on the thread count. With abandon_above (count entries), the
  // caller only asks whether each value is <= its bound: where options.early_abandonment and
  // the problem allow, a value above it may be a lower bound (EvaluationRequest).
  std::vector<double> Batch(const std::vector<double>& flat,
                            const std::vector<double>* abandon_above = nullptr);

  bool stopped() const { return stop_ != Termination::kNotRun; }
  Termination stop_reason() const { return stop_; }
  // Re-checks the time limit (tuners call this between iterations).
  bool CheckStop();
  long evaluations() const { return evaluations_; }
  long remaining() const { return options_.max_evaluations - evaluations_; }
  double best_value() const { return best_value_; }
  const std::vector<double>& best_x() const { return best_x_; }
  double elapsed_s() const;

  // The result: the best point and the history. termination applies unless a stop condition
  // of the wrapper (budget, time, target, callback) ended the run.
  TuneResult Finish(Termination termination, int native_code, const std::string& message);

 private:
  void Guard();  // throws StopRequested when stopped
  double Raw(const std::vector<double>& x, const EvaluationRequest& request, size_t n_grad,
             std::vector<double>* gradient) const;
  void Record(const std::vector<double>& x, double value, bool non_finite, bool abandoned = false);

  const Problem& problem_;
  TuneOptions options_;
  std::vector<Callback*> callbacks_;
  std::chrono::steady_clock::time_point start_;
  long evaluations_ = 0, gradient_evaluations_ = 0, non_finite_ = 0, abandoned_ = 0;
  double best_value_;
  std::vector<double> best_x_;
  std::vector<HistoryPoint> history_;
  Termination stop_ = Termination::kNotRun;
};

}  // namespace pzt::tune

#include "pzt/tune/objective.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

#include "pzt/core/errors.hpp"

namespace pzt::tune {

namespace {
double Finite(double v, bool* replaced) {
  *replaced = !std::isfinite(v);
  return *replaced ? kNonFinitePenalty : v;
}
}  // namespace

Objective::Objective(const Problem& problem, const TuneOptions& options,
                     const std::vector<Callback*>& callbacks)
    : problem_(problem),
      options_(options),
      callbacks_(callbacks),
      start_(std::chrono::steady_clock::now()),
      best_value_(std::numeric_limits<double>::infinity()) {
  problem.bounds().Validate(problem.name() + " bounds");
  options_.Validate(problem.dimension());
  if (!problem.thread_safe()) options_.threads = 1;
}

double Objective::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

bool Objective::CheckStop() {
  if (stop_ == Termination::kNotRun) {
    if (evaluations_ >= options_.max_evaluations)
      stop_ = Termination::kBudget;
    else if (elapsed_s() >= options_.time_limit_s)
      stop_ = Termination::kTimeLimit;
  }
  return stopped();
}

void Objective::Guard() {
  if (CheckStop()) throw StopRequested{};
}

double Objective::Raw(const std::vector<double>& x, const EvaluationRequest& request, size_t n_grad,
                      std::vector<double>* gradient) const {
  double v = problem_.Evaluate(x, request);
  if (gradient) {
    bool bad = !std::isfinite(v);
    for (size_t i = 0; i < n_grad; ++i) bad = bad || !std::isfinite((*gradient)[i]);
    // A non-finite slope would poison a gradient method's next step; flat is the safe guess.
    if (bad) std::fill(gradient->begin(), gradient->end(), 0.0);
  }
  return v;
}

void Objective::Record(const std::vector<double>& x, double value, bool non_finite,
                       bool abandoned) {
  ++evaluations_;
  if (non_finite) ++non_finite_;
  if (abandoned) ++abandoned_;
  const bool improved = value < best_value_;
  if (improved) {
    best_value_ = value;
    best_x_ = x;
    history_.push_back({evaluations_, value});
  }
  EvaluationEvent event;
  event.evaluations = evaluations_;
  event.budget = options_.max_evaluations;
  event.value = value;
  event.abandoned = abandoned;
  event.best = best_value_;
  event.improved = improved;
  event.elapsed_s = elapsed_s();
  event.x = &x;
  for (Callback* c : callbacks_)
    if (c->OnEvaluation(event) == CallbackAction::kStop && stop_ == Termination::kNotRun)
      stop_ = Termination::kCallbackStop;
  if (stop_ == Termination::kNotRun && best_value_ <= options_.target) stop_ = Termination::kTarget;
  CheckStop();
}

double Objective::Value(const std::vector<double>& x_in) {
  Guard();
  const std::vector<double> x = bounds().Clamp(x_in);
  bool bad = false;
  const double v = Finite(Raw(x, {}, 0, nullptr), &bad);
  Record(x, v, bad);
  return v;
}

double Objective::ValueAndGradient(const std::vector<double>& x_in, std::vector<double>* gradient) {
  Guard();
  const std::vector<double> x = bounds().Clamp(x_in);
  const size_t n = x.size();
  gradient->assign(n, 0.0);
  if (problem_.provides_gradient()) {
    EvaluationRequest request;
    request.gradient = gradient->data();
    bool bad = false;
    const double v = Finite(Raw(x, request, n, gradient), &bad);
    ++gradient_evaluations_;
    Record(x, v, bad);
    return v;
  }
  const double v = Value(x);
  ++gradient_evaluations_;
  const Bounds& b = bounds();
  for (size_t i = 0; i < n; ++i) {
    // Step relative to the width of the box: the gains differ by four orders of magnitude.
    const double h = 1e-6 * (b.upper[i] - b.lower[i]);
    std::vector<double> lo = x, hi = x;
    hi[i] = std::min(x[i] + h, b.upper[i]);
    lo[i] = std::max(x[i] - h, b.lower[i]);
    const double f_hi = hi[i] == x[i] ? v : Value(hi);
    const double f_lo = lo[i] == x[i] ? v : Value(lo);
    (*gradient)[i] = (f_hi - f_lo) / (hi[i] - lo[i]);
  }
  return v;
}

double Objective::ConstrainedValue(const std::vector<double>& x_in, std::vector<double>* gradient,
                                   std::vector<double>* constraints,
                                   std::vector<double>* jacobian) {
  Guard();
  const std::vector<double> x = bounds().Clamp(x_in);
  const size_t n = x.size();
  const size_t m = static_cast<size_t>(problem_.constraint_count());
  if ((gradient || jacobian) && !problem_.provides_gradient())
    throw InvalidArgument(problem_.name() +
                          ": constrained gradients need a problem with exact gradients");
  constraints->assign(m, 0.0);
  EvaluationRequest request;
  request.constraints = constraints->data();
  if (gradient) {
    gradient->assign(n, 0.0);
    request.gradient = gradient->data();
  }
  if (jacobian) {
    jacobian->assign(m * n, 0.0);
    request.constraint_jacobian = jacobian->data();
  }
  bool bad = false;
  const double v = Finite(Raw(x, request, gradient ? n : 0, gradient), &bad);
  for (double& g : *constraints) g = std::isfinite(g) ? g : kNonFinitePenalty;
  if (jacobian)
    for (double& j : *jacobian) j = std::isfinite(j) ? j : 0.0;
  if (gradient) ++gradient_evaluations_;
  // The best point is ranked in the penalised sense, the same for every tuner.
  bool bad_penalised = false;
  const double penalised = Finite(problem_.Penalised(v, constraints->data(), x), &bad_penalised);
  Record(x, penalised, bad || bad_penalised);
  return v;
}

std::vector<double> Objective::Batch(const std::vector<double>& flat,
                                     const std::vector<double>* abandon_above) {
  const size_t n = dimension();
  const size_t count = flat.size() / n;
  if (abandon_above && abandon_above->size() != count)
    throw InvalidArgument("Objective::Batch: one abandonment bound per candidate");
  const bool abandon = abandon_above && options_.early_abandonment && problem_.can_abandon();
  std::vector<double> values(count, std::numeric_limits<double>::infinity());
  if (CheckStop()) return values;
  const size_t todo = std::min(count, static_cast<size_t>(std::max(0L, remaining())));
  std::vector<std::vector<double>> points(todo);
  for (size_t i = 0; i < todo; ++i)
    points[i] =
        bounds().Clamp(std::vector<double>(flat.begin() + i * n, flat.begin() + (i + 1) * n));
  std::vector<double> raw(todo, 0.0);
  // char, not bool: threads write neighbouring entries (std::vector<bool> packs bits).
  std::vector<char> abandoned(todo, 0);
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    for (size_t i = next++; i < todo; i = next++) {
      try {
        EvaluationRequest request;
        bool stopped_early = false;
        if (abandon) {
          request.abandon_above = (*abandon_above)[i];
          request.abandoned = &stopped_early;
        }
        raw[i] = Raw(points[i], request, 0, nullptr);
        abandoned[i] = stopped_early;
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  const size_t workers = std::min(static_cast<size_t>(options_.threads), todo);
  std::vector<std::thread> pool;
  for (size_t t = 1; t < workers; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  for (size_t i = 0; i < todo; ++i) {
    bool bad = false;
    values[i] = Finite(raw[i], &bad);
    // Stop conditions met mid-batch (target, callback) leave the rest uncounted, exactly as a
    // one-by-one run would.
    if (stopped()) {
      values[i] = std::numeric_limits<double>::infinity();
      continue;
    }
    Record(points[i], values[i], bad, abandoned[i] != 0);
  }
  return values;
}

TuneResult Objective::Finish(Termination termination, int native_code, const std::string& message) {
  TuneResult r;
  r.x = best_x_;
  r.value = best_value_;
  r.evaluations = evaluations_;
  r.gradient_evaluations = gradient_evaluations_;
  r.non_finite_evaluations = non_finite_;
  r.abandoned_evaluations = abandoned_;
  r.wall_time_s = elapsed_s();
  r.termination = stopped() ? stop_ : termination;
  r.native_code = native_code;
  r.message =
      stopped() ? "stopped by the wrapper (" + TerminationName(stop_) + "); " + message : message;
  r.history = history_;
  return r;
}

}  // namespace pzt::tune

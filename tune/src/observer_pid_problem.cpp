#include "pzt/tune/observer_pid_problem.hpp"

#include <algorithm>

#include "pzt/core/errors.hpp"

namespace pzt::tune {

namespace {
constexpr double kPoleSeparation = 1e-3;  // [rad/s]
}  // namespace

ObserverPidProblem::ObserverPidProblem(const LoopSpec<double>& base, PidObjectiveOptions options,
                                       Bounds gain_bounds, double pole_lower_rad_per_s,
                                       double pole_upper_rad_per_s)
    : base_(base), options_(std::move(options)), gain_bounds_(std::move(gain_bounds)) {
  if (!(pole_lower_rad_per_s < pole_upper_rad_per_s && pole_upper_rad_per_s < 0))
    ThrowViolation("observer pole range upper", pole_upper_rad_per_s,
                   "lower < upper < 0 rad/s (stable observer)");
  bounds_ = gain_bounds_;
  for (int i = 0; i < 3; ++i) {
    bounds_.lower.push_back(pole_lower_rad_per_s);
    bounds_.upper.push_back(pole_upper_rad_per_s);
  }
  At(bounds_.Clamp(std::vector<double>(6, pole_upper_rad_per_s)));  // validates the rest
}

PidProblem ObserverPidProblem::At(const std::vector<double>& x) const {
  LoopSpec<double> spec = base_;
  // Sorted, so that the same observer always gets the same pole order; the design needs
  // distinct poles, and a tuner may put two on the same bound, so poles closer than
  // kPoleSeparation are pushed apart downwards (more negative: never an unstable one).
  std::array<double, 3> poles = {x.at(3), x.at(4), x.at(5)};
  std::sort(poles.begin(), poles.end());
  for (int i = 1; i >= 0; --i) poles[i] = std::min(poles[i], poles[i + 1] - kPoleSeparation);
  spec.controller.observer_poles_rad_per_s = poles;
  return PidProblem(spec, options_, gain_bounds_);
}

double ObserverPidProblem::Evaluate(const std::vector<double>& x,
                                    const EvaluationRequest& request) const {
  (void)request;  // no exact gradient: the wrapper differences
  return At(x).Evaluate({x[0], x[1], x[2]}, {});
}

}  // namespace pzt::tune

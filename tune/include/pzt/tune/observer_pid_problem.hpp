#pragma once
// The gains and the three observer poles tuned together: x = (Kp, Ki, Kd, p1, p2, p3), the
// poles in rad/s (negative). The thesis fixed the poles at -10, -11, -12 rad/s; freeing them
// gives a six-dimensional problem with a permutation symmetry (any order of the poles is the
// same observer), so it has six equivalent optima, and a cost that is flat in the poles
// wherever the feedforward matters little. Each evaluation builds the PID problem of its
// poles (the observer gain is recomputed from them) and evaluates the gains on it; gradients
// come from the wrapper's central differences. Poles less than 1e-3 rad/s apart are spread
// to that distance (the design needs distinct poles; a tuner may clamp two onto one bound).

#include <array>

#include "pzt/tune/pid_problem.hpp"

namespace pzt::tune {

class ObserverPidProblem : public Problem {
 public:
  // pole_lower < pole_upper < 0 [rad/s]: the range of every pole.
  ObserverPidProblem(const LoopSpec<double>& base, PidObjectiveOptions options, Bounds gain_bounds,
                     double pole_lower_rad_per_s, double pole_upper_rad_per_s);
  std::string name() const override { return "pid+observer"; }
  const Bounds& bounds() const override { return bounds_; }
  // The gains, then the observer's poles [rad/s].
  std::vector<std::string> parameter_names() const override {
    return {"Kp", "Ki", "Kd", "p1_rad_per_s", "p2_rad_per_s", "p3_rad_per_s"};
  }
  double Evaluate(const std::vector<double>& x, const EvaluationRequest& request) const override;
  // The PID problem of the poles in x[3..5] (for reports of the best point).
  PidProblem At(const std::vector<double>& x) const;

 private:
  LoopSpec<double> base_;
  PidObjectiveOptions options_;
  Bounds gain_bounds_, bounds_;
};

}  // namespace pzt::tune

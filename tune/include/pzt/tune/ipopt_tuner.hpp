#pragma once
// Ipopt (interior point, local) through its TNLP interface. Gradients come from the problem
// when it provides them (the PID problem: forward-mode autodiff with ceres::Jet through the
// templated kernel) and otherwise from central differences in the Objective wrapper, counted
// as 2 n + 1 evaluations. The Hessian is Ipopt's limited-memory quasi-Newton approximation.
// The problem's constraints (the PID problem: maximum overshoot) are passed to Ipopt as
// constraints g(x) <= 0 when the problem has exact gradients; otherwise its penalised form is
// minimised. Exceptions inside the TNLP methods are stored, the solve is stopped (the method
// returns false and the next intermediate callback asks Ipopt to stop), and rethrown after.

#include <string>

#include "pzt/tune/tuner.hpp"

namespace pzt::tune {

struct IpoptOptions {
  double tolerance = 1e-8;  // Ipopt's tol: scaled NLP error at convergence
  int max_iterations = 200;
  // Pass the problem's constraints to Ipopt (needs exact gradients); false = penalised form.
  bool use_constraints = true;
  int print_level = 0;  // Ipopt's print_level, 0..12
  void Validate() const;
};

class IpoptTuner : public TunerWith<IpoptOptions> {
 public:
  explicit IpoptTuner(IpoptOptions options = {}) : TunerWith(options, "ipopt", false) {}
  TunerOutcome Run(Objective& objective, const TuneOptions& options,
                   std::mt19937_64& rng) const override;
};

}  // namespace pzt::tune

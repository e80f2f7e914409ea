#pragma once
// A problem is what a tuner minimises: hard box bounds and a fitness on a flat vector
// (pagmo2's problem, reduced to what we need). Tuners never call it directly: they go through
// the Objective wrapper (objective.hpp), which counts, guards and records every evaluation.

#include <limits>
#include <string>
#include <vector>

namespace pzt::tune {

struct Bounds {
  std::vector<double> lower, upper;
  size_t size() const { return lower.size(); }
  // Throws InvalidArgument unless both have the same non-zero size and every
  // lower < upper, all finite.
  void Validate(const std::string& where = "Bounds") const;
  bool Contains(const std::vector<double>& x) const;
  std::vector<double> Clamp(std::vector<double> x) const;
};

// What one evaluation asks for beyond the value. With constraints == nullptr the problem folds
// its constraints into the value as a penalty (the "penalised form" every tuner can use); with
// a buffer it returns the bare objective and the constraint values g_i(x) <= 0 separately (for
// constraint-aware tuners such as Ipopt).
struct EvaluationRequest {
  double* gradient = nullptr;             // dimension() entries, only if provides_gradient()
  double* constraints = nullptr;          // constraint_count() entries
  double* constraint_jacobian = nullptr;  // row-major constraint_count() x dimension()
  // The caller only needs to know whether the value is <= this. A problem that can_abandon()
  // may then stop once its cost provably exceeds it, return a lower bound above it and set
  // *abandoned. Infinity: evaluate in full.
  double abandon_above = std::numeric_limits<double>::infinity();
  bool* abandoned = nullptr;
};

class Problem {
 public:
  virtual ~Problem() = default;
  virtual std::string name() const = 0;
  virtual const Bounds& bounds() const = 0;
  size_t dimension() const { return bounds().size(); }
  // One name per dimension, as results name the point's entries (runs.csv's columns); the
  // default is x1, x2, ...
  virtual std::vector<std::string> parameter_names() const;
  // x inside bounds(). May return a non-finite value: the wrapper replaces it by a penalty.
  virtual double Evaluate(const std::vector<double>& x, const EvaluationRequest& request) const = 0;
  // Exact gradients (and constraint Jacobians); without them the wrapper uses finite
  // differences.
  virtual bool provides_gradient() const { return false; }
  virtual int constraint_count() const { return 0; }
  virtual std::vector<std::string> constraint_names() const { return {}; }
  // The penalised value from the bare objective f and the constraints g (as Evaluate returns
  // them without a constraints buffer); ranks the points of constrained runs.
  virtual double Penalised(double f, const double* g, const std::vector<double>& x) const {
    (void)g;
    (void)x;
    return f;
  }
  // Evaluate honours EvaluationRequest::abandon_above (without gradients or constraints).
  virtual bool can_abandon() const { return false; }
  // Evaluate may be called concurrently from several threads.
  virtual bool thread_safe() const { return true; }
  // A known minimiser and its value, for test problems; empty when unknown.
  virtual std::vector<double> known_minimum() const { return {}; }
};

// Test problems with known optima, reused by the tests and the benchmarks.
//   sphere:     f = sum (x_i - c_i)^2, minimum 0 at c (offset from the centre of the box, so
//               that a tuner that only samples the centre does not win by accident)
//   Rosenbrock: f = sum 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2, minimum 0 at (1, ..., 1)
class SphereProblem : public Problem {
 public:
  explicit SphereProblem(int dimension = 3, double half_width = 5.0);
  std::string name() const override { return "sphere"; }
  const Bounds& bounds() const override { return bounds_; }
  double Evaluate(const std::vector<double>& x, const EvaluationRequest& request) const override;
  bool provides_gradient() const override { return true; }
  std::vector<double> known_minimum() const override { return centre_; }

 private:
  Bounds bounds_;
  std::vector<double> centre_;
};

class RosenbrockProblem : public Problem {
 public:
  explicit RosenbrockProblem(int dimension = 2, double lower = -2.0, double upper = 2.0);
  std::string name() const override { return "rosenbrock"; }
  const Bounds& bounds() const override { return bounds_; }
  double Evaluate(const std::vector<double>& x, const EvaluationRequest& request) const override;
  bool provides_gradient() const override { return true; }
  std::vector<double> known_minimum() const override {
    return std::vector<double>(bounds_.size(), 1.0);
  }

 private:
  Bounds bounds_;
};

}  // namespace pzt::tune

#include "pzt/tune/problem.hpp"

#include <algorithm>
#include <cmath>

#include "pzt/core/errors.hpp"

namespace pzt::tune {

void Bounds::Validate(const std::string& where) const {
  if (lower.empty()) ThrowViolation(where + ".lower.size()", 0, "> 0");
  if (lower.size() != upper.size())
    ThrowViolation(where + ".upper.size()", upper.size(),
                   "== lower.size() = " + std::to_string(lower.size()));
  for (size_t i = 0; i < lower.size(); ++i) {
    const std::string at = where + "[" + std::to_string(i) + "]";
    if (!std::isfinite(lower[i])) ThrowViolation(at + ".lower", lower[i], "finite");
    if (!std::isfinite(upper[i])) ThrowViolation(at + ".upper", upper[i], "finite");
    if (!(lower[i] < upper[i]))
      ThrowViolation(at + ".upper", upper[i], "> lower = " + std::to_string(lower[i]));
  }
}

bool Bounds::Contains(const std::vector<double>& x) const {
  if (x.size() != size()) return false;
  for (size_t i = 0; i < x.size(); ++i)
    if (!(x[i] >= lower[i] && x[i] <= upper[i])) return false;
  return true;
}

std::vector<double> Bounds::Clamp(std::vector<double> x) const {
  for (size_t i = 0; i < x.size() && i < size(); ++i) {
    // NaN components go to the lower bound rather than leaking into the problem.
    x[i] = std::isnan(x[i]) ? lower[i] : std::clamp(x[i], lower[i], upper[i]);
  }
  return x;
}

SphereProblem::SphereProblem(int dimension, double half_width) {
  if (dimension < 1) ThrowViolation("SphereProblem::dimension", dimension, ">= 1");
  for (int i = 0; i < dimension; ++i) {
    bounds_.lower.push_back(-half_width);
    bounds_.upper.push_back(half_width);
    centre_.push_back(half_width * (0.3 - 0.1 * i));
  }
  bounds_.Validate("SphereProblem bounds");
}

double SphereProblem::Evaluate(const std::vector<double>& x,
                               const EvaluationRequest& request) const {
  double f = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double d = x[i] - centre_[i];
    f += d * d;
    if (request.gradient) request.gradient[i] = 2.0 * d;
  }
  return f;
}

RosenbrockProblem::RosenbrockProblem(int dimension, double lower, double upper) {
  if (dimension < 2) ThrowViolation("RosenbrockProblem::dimension", dimension, ">= 2");
  bounds_.lower.assign(dimension, lower);
  bounds_.upper.assign(dimension, upper);
  bounds_.Validate("RosenbrockProblem bounds");
}

double RosenbrockProblem::Evaluate(const std::vector<double>& x,
                                   const EvaluationRequest& request) const {
  double f = 0.0;
  if (request.gradient) std::fill(request.gradient, request.gradient + x.size(), 0.0);
  for (size_t i = 0; i + 1 < x.size(); ++i) {
    const double a = x[i + 1] - x[i] * x[i];
    const double b = 1.0 - x[i];
    f += 100.0 * a * a + b * b;
    if (request.gradient) {
      request.gradient[i] += -400.0 * a * x[i] - 2.0 * b;
      request.gradient[i + 1] += 200.0 * a;
    }
  }
  return f;
}

std::vector<std::string> Problem::parameter_names() const {
  std::vector<std::string> names;
  for (size_t i = 1; i <= dimension(); ++i) names.push_back("x" + std::to_string(i));
  return names;
}

}  // namespace pzt::tune

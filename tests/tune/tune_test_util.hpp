#pragma once
// The small PID problem of the tune tests and its optimum, established independently of the
// tuners by a grid search followed by a dense one-dimensional scan.

#include <algorithm>
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "pzt/tune/pid_problem.hpp"

namespace pzt::tune::testing {

// d cost / d x[i] by a central difference with step relative_step x[i], the truth the tests
// hold analytic and autodiff gradients to.
inline double CentralDifference(const Problem& problem, const std::vector<double>& x, int i,
                                double relative_step = 1e-4) {
  const double h = relative_step * x[i];
  std::vector<double> hi = x, lo = x;
  hi[i] += h;
  lo[i] -= h;
  return (problem.Evaluate(hi, {}) - problem.Evaluate(lo, {})) / (2 * h);
}

// Hybrid thesis loop, 80 V step, IAE over [0, 0.1] s, gains in [0, 200] x [0, 200] x [0, 0.1].
// Its optimum lies on the Kp upper and Ki lower bounds with Kd interior (~0.04), and the
// cost varies by a factor ~200 over the box, so "within 1 %" is a real requirement.
inline const PidProblem& SmallPidProblem() {
  static const PidProblem problem = [] {
    PidObjectiveOptions o;
    o.index = IndexKind::kIAE;
    o.scenarios[0].t_end_s = 0.1;
    return PidProblem(LoopSpec<double>{}, o, {{0.0, 0.0, 0.0}, {200.0, 200.0, 0.1}});
  }();
  return problem;
}

struct KnownOptimum {
  std::vector<double> x;
  double value = 0.0;
};

inline const KnownOptimum& SmallPidOptimum() {
  static const KnownOptimum optimum = [] {
    const PidProblem& p = SmallPidProblem();
    const Bounds& b = p.bounds();
    KnownOptimum best{{}, std::numeric_limits<double>::infinity()};
    const int n = 8;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j)
        for (int k = 0; k <= n; ++k) {
          std::vector<double> x(3);
          const int idx[3] = {i, j, k};
          for (int d = 0; d < 3; ++d) x[d] = b.lower[d] + (b.upper[d] - b.lower[d]) * idx[d] / n;
          const double f = p.Evaluate(x, {});
          if (f < best.value) best = {x, f};
        }
    // Refine each coordinate in turn by dense scans around the grid optimum.
    for (int sweep = 0; sweep < 2; ++sweep)
      for (int d = 0; d < 3; ++d) {
        const double width = (b.upper[d] - b.lower[d]) / n;
        const double lo = std::max(b.lower[d], best.x[d] - width);
        const double hi = std::min(b.upper[d], best.x[d] + width);
        for (int s = 0; s <= 200; ++s) {
          std::vector<double> x = best.x;
          x[d] = lo + (hi - lo) * s / 200.0;
          const double f = p.Evaluate(x, {});
          if (f < best.value) best = {x, f};
        }
      }
    return best;
  }();
  return optimum;
}

// 1 % of the optimum, or of floor when the optimum is zero (the test functions: floor 1).
inline ::testing::AssertionResult WithinOnePercent(double value, double optimum, double floor) {
  const double allowed = 0.01 * std::max(std::abs(optimum), floor);
  if (value - optimum <= allowed) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "value " << value << ", optimum " << optimum << ", excess " << value - optimum
         << " > allowed " << allowed;
}

}  // namespace pzt::tune::testing

#include "pzt/sweep/stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pzt/core/errors.hpp"

namespace pzt::sweep {

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) throw InvalidArgument("Quantile of an empty sample");
  if (!(q >= 0.0 && q <= 1.0)) ThrowViolation("Quantile q", q, "0 <= q <= 1");
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(position));
  const size_t above = std::min(below + 1, values.size() - 1);
  const double fraction = position - static_cast<double>(below);
  // No interpolation at an order statistic or between equal (maybe infinite) neighbours:
  // 0 x infinity would give NaN.
  if (fraction == 0.0 || values[below] == values[above]) return values[below];
  return values[below] + fraction * (values[above] - values[below]);
}

double BestSoFar(const std::vector<tune::HistoryPoint>& history, long evaluations) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& point : history) {
    if (point.evaluations > evaluations) break;
    best = point.best;
  }
  return best;
}

long EvaluationsToReach(const std::vector<tune::HistoryPoint>& history, double target) {
  for (const auto& point : history)
    if (point.best <= target) return point.evaluations;
  return -1;
}

double ExpectedRunningTime(const std::vector<Attempt>& attempts) {
  double total = 0.0;
  long successes = 0;
  for (const auto& a : attempts) {
    const bool reached = a.evaluations_to_reach >= 0;
    total += static_cast<double>(reached ? a.evaluations_to_reach : a.evaluations_used);
    successes += reached ? 1 : 0;
  }
  return successes == 0 ? std::numeric_limits<double>::infinity()
                        : total / static_cast<double>(successes);
}

double SuccessRate(const std::vector<Attempt>& attempts) {
  if (attempts.empty()) return 0.0;
  const auto successes = std::count_if(attempts.begin(), attempts.end(), [](const Attempt& a) {
    return a.evaluations_to_reach >= 0;
  });
  return static_cast<double>(successes) / static_cast<double>(attempts.size());
}

double TargetValue(double best, double eps) { return best + eps * std::fabs(best); }

}  // namespace pzt::sweep

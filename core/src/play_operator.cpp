#include "pzt/core/play_operator.hpp"

#include <cmath>

#include "pzt/core/errors.hpp"

namespace pzt {

void PlayOperator::Validate() const {
  if (thresholds.empty() || thresholds.size() != weights.size())
    throw InvalidArgument("PlayOperator: " + std::to_string(thresholds.size()) +
                          " thresholds and " + std::to_string(weights.size()) +
                          " weights; needs as many of each, at least one");
  for (size_t j = 0; j < thresholds.size(); ++j) {
    const std::string at = "[" + std::to_string(j) + "]";
    if (!std::isfinite(thresholds[j]))
      ThrowViolation("PlayOperator::thresholds" + at, thresholds[j], "finite");
    if (!std::isfinite(weights[j]))
      ThrowViolation("PlayOperator::weights" + at, weights[j], "finite");
    if (j == 0 && thresholds[0] != 0.0)
      ThrowViolation("PlayOperator::thresholds[0]", thresholds[0], "0 (the linear term)");
    if (j > 0 && !(thresholds[j] > thresholds[j - 1]))
      ThrowViolation("PlayOperator::thresholds" + at, thresholds[j], "increasing");
  }
}

bool PlayOperator::Invertible() const {
  if (weights.empty() || !(weights[0] > 0)) return false;
  return std::all_of(weights.begin(), weights.end(), [](double w) { return w >= 0; });
}

double PlayOperator::TotalWeight() const {
  double sum = 0.0;
  for (double w : weights) sum += w;
  return sum;
}

PlayOperator PlayOperator::Inverse() const {
  Validate();
  if (!(weights[0] > 0))
    ThrowViolation("PlayOperator::weights[0]", weights[0],
                   "> 0 for an inverse (with w0 = 0 the operator is flat after every reversal)");
  for (size_t j = 1; j < weights.size(); ++j)
    if (!(weights[j] >= 0))
      ThrowViolation("PlayOperator::weights[" + std::to_string(j) + "]", weights[j],
                     ">= 0 for an inverse");
  PlayOperator inverse;
  const size_t n = weights.size();
  inverse.thresholds.resize(n);
  inverse.weights.resize(n);
  double previous_sum = 0.0;
  for (size_t j = 0; j < n; ++j) {
    double s = 0.0, sum = 0.0;
    for (size_t i = 0; i <= j; ++i) {
      s += weights[i] * (thresholds[j] - thresholds[i]);
      sum += weights[i];
    }
    inverse.thresholds[j] = s;
    inverse.weights[j] = j == 0 ? 1.0 / weights[0] : -weights[j] / (sum * previous_sum);
    previous_sum = sum;
  }
  return inverse;
}

}  // namespace pzt

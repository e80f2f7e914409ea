#pragma once
// Standard errors, 95 % intervals and correlations of the free parameters from the Jacobian at
// the solution (ceres::Covariance), scaled by the residual variance 2 cost / (N - p).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "pzt/identify/model.hpp"

namespace ceres {
class Problem;
}

namespace pzt::identify {

struct Uncertainty {
  // False when the Jacobian is rank-deficient (a flat direction: the free parameters are not
  // all identifiable from these logs) or the covariance failed; message says which.
  bool available = false;
  std::string message;
  std::vector<std::string> names;  // free parameters, in the order of the matrices
  std::vector<double> value, std_error, ci_low, ci_high;
  Eigen::MatrixXd correlation;
  // The model's identifiable combinations (Model::Identifiable), with standard errors (NaN
  // when the covariance is not available).
  struct CombinationValue {
    std::string name, unit;
    double value = 0.0, std_error = 0.0;
  };
  std::vector<CombinationValue> combinations;
  const CombinationValue* Combination(const std::string& name) const;
};

// One free parameter in solver coordinates: block, index, name, physical value, whether the
// solver sees its logarithm, and its unit factor (physical = internal * factor when linear).
struct FreeCoordinate {
  const double* block;
  int index;
  std::string name;
  double value;
  bool logarithmic;
  double unit_factor;
};

// samples: residual count; cost: Ceres' final cost. ci95 of a logarithmic parameter is
// exp(theta +- 1.96 sigma): asymmetric and positive. physical_block: the model's parameters in
// solver coordinates, for the combinations.
Uncertainty ComputeUncertainty(ceres::Problem& problem, const std::vector<FreeCoordinate>& free,
                               size_t samples, double cost, const Model& model,
                               const double* physical_block);

}  // namespace pzt::identify

#pragma once
// A robust loss per sample for the costs of model_cost.hpp.

#include <memory>

#include <ceres/ceres.h>

namespace pzt::identify {

// Applies a robust loss to every sample of a block. Ceres applies the LossFunction given to
// AddResidualBlock to a block's whole squared norm, and here a block is a whole log, so the
// loss would down-weight logs, not outliers. Each residual r becomes sign(r) sqrt(rho(r^2)):
// the cost is then exactly 1/2 sum rho(r_i^2) and its gradient exact; Gauss-Newton sees
// J_i rho'(s) r / sqrt(rho(s)).
class PerSampleLoss : public ceres::CostFunction {
 public:
  PerSampleLoss(ceres::CostFunction* inner, std::shared_ptr<const ceres::LossFunction> loss);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  std::shared_ptr<const ceres::LossFunction> loss_;
};

}  // namespace pzt::identify

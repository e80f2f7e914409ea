#include "pzt/identify/log_cost.hpp"

#include <cmath>

namespace pzt::identify {

PerSampleLoss::PerSampleLoss(ceres::CostFunction* inner,
                             std::shared_ptr<const ceres::LossFunction> loss)
    : inner_(inner), loss_(std::move(loss)) {
  set_num_residuals(inner->num_residuals());
  *mutable_parameter_block_sizes() = inner->parameter_block_sizes();
}

bool PerSampleLoss::Evaluate(double const* const* parameters, double* residuals,
                             double** jacobians) const {
  if (!inner_->Evaluate(parameters, residuals, jacobians)) return false;
  const auto& sizes = parameter_block_sizes();
  for (int i = 0; i < num_residuals(); ++i) {
    const double r = residuals[i], s = r * r;
    double rho[3];
    loss_->Evaluate(s, rho);
    const double root = std::sqrt(rho[0]);
    // d sqrt(rho(r^2)) / dr = rho'(s) |r| / sqrt(rho(s)), which tends to 1 as r -> 0.
    const double scale = root > 1e-300 ? rho[1] * std::abs(r) / root : 1.0;
    residuals[i] = std::copysign(root, r);
    if (!jacobians) continue;
    for (size_t b = 0; b < sizes.size(); ++b)
      if (jacobians[b])
        for (int j = 0; j < sizes[b]; ++j) jacobians[b][i * sizes[b] + j] *= scale;
  }
  return true;
}

}  // namespace pzt::identify

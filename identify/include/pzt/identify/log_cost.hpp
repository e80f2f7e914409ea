#pragma once
// The least-squares cost of one log: one residual per sample, (measured - predicted) in
// micrometres. Micrometres rather than metres so that Ceres' absolute gradient tolerance and
// the cost it prints mean something at stage scale.

#include <memory>
#include <vector>

#include <ceres/ceres.h>

#include "pzt/identify/log_model.hpp"
#include "pzt/identify/parameter_spec.hpp"

namespace pzt::identify {

constexpr double kResidualPerMetre = 1e6;

// Parameter blocks: the physical block (solver coordinates, parameter_spec.hpp) and the log's
// nuisance block {offset [um], h0 [um], delay [ms]} (kNuisanceUnit). A run that diverges returns
// false, which Ceres treats as an infeasible step, so no NaN reaches the solver.
struct LogCostFunctor {
  const SampledSignal* input;
  const std::vector<double>* y_m;
  double n = 1.0;
  bool with_delay = false;
  ModelOptions model;

  template <typename T>
  bool operator()(const T* physical, const T* nuisance, T* residuals) const {
    const StageParameters<T> plant = StageFromInternal(physical, n);
    const T nuisance_si[kNuisanceCount] = {nuisance[0] * kNuisanceUnit[0],
                                           nuisance[1] * kNuisanceUnit[1],
                                           nuisance[2] * kNuisanceUnit[2]};
    const std::vector<double>& y = *y_m;
    return PredictLog(plant, *input, nuisance_si, with_delay, model,
                      [&](size_t i, const T& p) { residuals[i] = (y[i] - p) * kResidualPerMetre; });
  }
};

// One log's residual block for Ceres: AutoDiffCostFunction over LogCostFunctor with the
// residual count set at run time.
ceres::CostFunction* MakeLogCost(const LogCostFunctor& functor);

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

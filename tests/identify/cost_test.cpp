// The cost of one log: the lean open-loop kernel against StageLoop, autodiff against finite
// differences, a diverging run, and the per-sample robust loss.

#include <memory>

#include <gtest/gtest.h>

#include "identify_test_util.hpp"
#include "pzt/core/simulation.hpp"
#include "pzt/identify/log_cost.hpp"

namespace pzt::identify {
namespace {

struct Evaluated {
  std::vector<double> residuals, jacobian_physical, jacobian_nuisance;
};

Evaluated Evaluate(const ceres::CostFunction& cost, const double* physical, const double* nuisance,
                   size_t n, bool with_jacobian) {
  Evaluated e{std::vector<double>(n), std::vector<double>(n * kPhysicalCount),
              std::vector<double>(n * kNuisanceCount)};
  const double* parameters[] = {physical, nuisance};
  double* jacobians[] = {e.jacobian_physical.data(), e.jacobian_nuisance.data()};
  EXPECT_TRUE(cost.Evaluate(parameters, e.residuals.data(), with_jacobian ? jacobians : nullptr));
  return e;
}

std::array<double, kPhysicalCount> Internal(const StageParams& p) {
  std::array<double, kPhysicalCount> theta;
  const auto values = PhysicalFromStage(p);
  for (int i = 0; i < kPhysicalCount; ++i) theta[i] = ToInternal(i, values[i]);
  return theta;
}

TEST(identify_StageOpenLoop, AgreesWithTheFullLoopInOpenLoop) {
  const StageLog log = testing::Generated(Excitation::kMultisine, 0.3, 1);
  const StageParams p;
  LoopSpec<double> spec;
  spec.plant = spec.model = p;
  spec.controller.mode = LoopMode::kOpenLoop;
  spec.reference = std::make_shared<SampledSignal>(log.t_s, log.u_V);
  SimulationOptions sim;
  sim.t_end_s = log.t_s.back();
  sim.integrator.relative_tolerance = sim.integrator.absolute_tolerance = 1e-11;
  sim.output.interval_s = 1e-4;
  Trace trace;
  SimulateTrace(PrepareLoopSpec(spec), sim, &trace);
  const std::vector<double> x = PredictOutput(p, log, 0.0, 0.0, 0.0, ModelOptions{});
  ASSERT_EQ(trace.size(), x.size());
  double worst = 0;
  for (size_t i = 0; i < x.size(); ++i) worst = std::max(worst, std::abs(x[i] - trace.x_m[i]));
  EXPECT_LT(worst, 2e-9);  // RK4 at the sample interval against DP45 at 1e-11: under 2 nm
}

TEST(identify_LogCost, JacobianMatchesCentralDifferences) {
  const StageLog log = testing::Generated(Excitation::kRandomTriangles, 0.2, 2);
  const SampledSignal input(log.t_s, log.u_V);
  std::unique_ptr<ceres::CostFunction> cost(
      MakeLogCost({&input, &log.y_m, 1.0, /*with_delay=*/true, ModelOptions{}}));
  StageParams p;
  p.alpha = 0.3;  // away from the data's truth, so residuals are not just noise
  std::array<double, kPhysicalCount> theta = Internal(p);
  std::array<double, kNuisanceCount> nuisance = {0.5, 0.2, 0.05};  // um, um, ms
  const Evaluated at = Evaluate(*cost, theta.data(), nuisance.data(), log.size(), true);
  auto check_column = [&](double* block, int block_size, int index, const std::vector<double>& jac,
                          const std::string& name) {
    const double h = 1e-6 * std::max(1.0, std::abs(block[index]));
    const double saved = block[index];
    block[index] = saved + h;
    const Evaluated plus = Evaluate(*cost, theta.data(), nuisance.data(), log.size(), false);
    block[index] = saved - h;
    const Evaluated minus = Evaluate(*cost, theta.data(), nuisance.data(), log.size(), false);
    block[index] = saved;
    double worst = 0, scale = 0;
    for (size_t i = 0; i < log.size(); ++i) {
      const double fd = (plus.residuals[i] - minus.residuals[i]) / (2 * h);
      worst = std::max(worst, std::abs(fd - jac[i * block_size + index]));
      scale = std::max(scale, std::abs(fd));
    }
    EXPECT_GT(scale, 0.0) << name;
    EXPECT_LE(worst, 1e-5 * scale) << name;
  };
  for (int i = 0; i < kPhysicalCount; ++i)
    check_column(theta.data(), kPhysicalCount, i, at.jacobian_physical, PhysicalNames()[i]);
  for (int i = 0; i < kNuisanceCount; ++i)
    check_column(nuisance.data(), kNuisanceCount, i, at.jacobian_nuisance, NuisanceNames()[i]);
}

TEST(identify_LogCost, ADivergingRunReturnsFalseInsteadOfNaN) {
  const StageLog log = testing::Generated(Excitation::kTriangle, 0.2, 3);
  const SampledSignal input(log.t_s, log.u_V);
  ModelOptions model;
  model.divergence_limit_m = 1e-3;
  std::unique_ptr<ceres::CostFunction> cost(MakeLogCost({&input, &log.y_m, 1.0, false, model}));
  StageParams p;
  p.gamma_per_V = -0.5;  // beta + gamma < 0: h runs away
  const std::array<double, kPhysicalCount> theta = Internal(p);
  const std::array<double, kNuisanceCount> nuisance = {0, 0, 0};
  const double* parameters[] = {theta.data(), nuisance.data()};
  std::vector<double> residuals(log.size());
  EXPECT_FALSE(cost->Evaluate(parameters, residuals.data(), nullptr));
}

TEST(identify_PerSampleLoss, CostIsTheSumOfTheLossAndItsGradientExact) {
  const StageLog log = testing::Generated(Excitation::kTriangle, 0.1, 4);
  const SampledSignal input(log.t_s, log.u_V);
  const LogCostFunctor functor{&input, &log.y_m, 1.0, false, ModelOptions{}};
  const double scale_um = 0.5;
  auto huber = std::make_shared<ceres::HuberLoss>(scale_um);
  PerSampleLoss robust(MakeLogCost(functor), huber);
  std::unique_ptr<ceres::CostFunction> plain(MakeLogCost(functor));
  StageParams p;
  p.d_m_per_V *= 1.02;  // residuals of a few um: many samples beyond the Huber scale
  std::array<double, kPhysicalCount> theta = Internal(p);
  const std::array<double, kNuisanceCount> nuisance = {0, 0, 0};
  const Evaluated r = Evaluate(robust, theta.data(), nuisance.data(), log.size(), true);
  const Evaluated q = Evaluate(*plain, theta.data(), nuisance.data(), log.size(), true);
  double robust_sum = 0, loss_sum = 0, gradient = 0, loss_gradient = 0;
  for (size_t i = 0; i < log.size(); ++i) {
    double rho[3];
    huber->Evaluate(q.residuals[i] * q.residuals[i], rho);
    robust_sum += r.residuals[i] * r.residuals[i];
    loss_sum += rho[0];
    // d/d(theta_d) of 1/2 sum rho(r^2) = sum rho' r dr/dtheta.
    gradient += r.residuals[i] * r.jacobian_physical[i * kPhysicalCount + 3];
    loss_gradient += rho[1] * q.residuals[i] * q.jacobian_physical[i * kPhysicalCount + 3];
  }
  EXPECT_NEAR(robust_sum, loss_sum, 1e-9 * loss_sum);
  EXPECT_NEAR(gradient, loss_gradient, 1e-9 * std::abs(loss_gradient));
  EXPECT_GT(loss_sum, 0);
}

}  // namespace
}  // namespace pzt::identify

// The cost of one log: the lean open-loop kernel against StageLoop, a diverging run, and the
// per-sample robust loss. The Jacobian against central differences is the registry's battery's
// (model_battery_test.cpp), for every model.

#include <algorithm>
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "identify_test_util.hpp"
#include "pzt/core/simulation.hpp"
#include "pzt/identify/log_cost.hpp"
#include "pzt/identify/model_cost.hpp"
#include "pzt/models/piezo_stage_system.hpp"

namespace pzt::identify {
namespace {

constexpr int kParams = PiezoStage::kParameters;
constexpr int kNuisance = kNuisanceBase + PiezoStage::kStates;
const ModelPtr kModel = FindModel("piezo-stage");
const ModelOptions kOptions;

// The cost of a log with the stage model.
ceres::CostFunction* StageCost(const SampledSignal& input, const std::vector<double>& y,
                               bool with_delay, const ModelOptions& options = kOptions) {
  return kModel->MakeCost(
      {&input, &y, SimulationInput{&input, InitialStateKind::kRest, &options}, with_delay, 0});
}

std::vector<double> Predict(const StageParams& p, const StageLog& log) {
  return PredictOutput(*kModel, PiezoStage::Values(p), log, std::vector<double>(kNuisance, 0.0),
                       InitialStateKind::kRest, kOptions);
}

struct Evaluated {
  std::vector<double> residuals, jacobian_physical, jacobian_nuisance;
};

Evaluated Evaluate(const ceres::CostFunction& cost, const double* physical, const double* nuisance,
                   size_t n, bool with_jacobian) {
  Evaluated e{std::vector<double>(n), std::vector<double>(n * kParams),
              std::vector<double>(n * kNuisance)};
  const double* parameters[] = {physical, nuisance};
  double* jacobians[] = {e.jacobian_physical.data(), e.jacobian_nuisance.data()};
  EXPECT_TRUE(cost.Evaluate(parameters, e.residuals.data(), with_jacobian ? jacobians : nullptr));
  return e;
}

std::array<double, kParams> Internal(const StageParams& p) {
  std::array<double, kParams> theta;
  const auto values = PiezoStage::Values(p);
  for (int i = 0; i < kParams; ++i) theta[i] = ToSolver(kModel->Parameters()[i], values[i]);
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
  const std::vector<double> x = Predict(p, log);
  ASSERT_EQ(trace.size(), x.size());
  double worst = 0;
  for (size_t i = 0; i < x.size(); ++i) worst = std::max(worst, std::abs(x[i] - trace.x_m[i]));
  EXPECT_LT(worst, 2e-9);  // RK4 at the sample interval against DP45 at 1e-11: under 2 nm
}

TEST(identify_LogCost, ADivergingRunReturnsFalseInsteadOfNaN) {
  const StageLog log = testing::Generated(Excitation::kTriangle, 0.2, 3);
  const SampledSignal input(log.t_s, log.u_V);
  ModelOptions model;
  model.divergence_limit_m = 1e-3;
  std::unique_ptr<ceres::CostFunction> cost(StageCost(input, log.y_m, false, model));
  StageParams p;
  p.gamma_per_V = -0.5;  // beta + gamma < 0: h runs away
  const std::array<double, kParams> theta = Internal(p);
  const std::array<double, kNuisance> nuisance = {};
  const double* parameters[] = {theta.data(), nuisance.data()};
  std::vector<double> residuals(log.size());
  EXPECT_FALSE(cost->Evaluate(parameters, residuals.data(), nullptr));
}

// A trial step can take log m so far down that m underflows to 0: the candidate is refused
// (found by scripts/sanitize.sh as a division by zero in the pole of m s^2 + b s + k).
TEST(identify_LogCost, AMassThatUnderflowsToZeroIsRefused) {
  const StageLog log = testing::Generated(Excitation::kTriangle, 0.2, 3);
  const SampledSignal input(log.t_s, log.u_V);
  std::unique_ptr<ceres::CostFunction> cost(StageCost(input, log.y_m, false));
  std::array<double, kParams> theta = Internal(StageParams{});
  theta[PiezoStage::kM] = -1e4;  // exp(-1e4) == 0
  const std::array<double, kNuisance> nuisance = {};
  const double* parameters[] = {theta.data(), nuisance.data()};
  std::vector<double> residuals(log.size());
  EXPECT_FALSE(cost->Evaluate(parameters, residuals.data(), nullptr));
  EXPECT_TRUE(std::isnan(PiezoStage::Pole(0.0, 4378.67, 3e5)));
}

TEST(identify_PerSampleLoss, CostIsTheSumOfTheLossAndItsGradientExact) {
  const StageLog log = testing::Generated(Excitation::kTriangle, 0.1, 4);
  const SampledSignal input(log.t_s, log.u_V);
  const double scale_um = 0.5;
  auto huber = std::make_shared<ceres::HuberLoss>(scale_um);
  PerSampleLoss robust(StageCost(input, log.y_m, false), huber);
  std::unique_ptr<ceres::CostFunction> plain(StageCost(input, log.y_m, false));
  StageParams p;
  p.d_m_per_V *= 1.02;  // residuals of a few um: many samples beyond the Huber scale
  std::array<double, kParams> theta = Internal(p);
  const std::array<double, kNuisance> nuisance = {};
  const Evaluated r = Evaluate(robust, theta.data(), nuisance.data(), log.size(), true);
  const Evaluated q = Evaluate(*plain, theta.data(), nuisance.data(), log.size(), true);
  double robust_sum = 0, loss_sum = 0, gradient = 0, loss_gradient = 0;
  for (size_t i = 0; i < log.size(); ++i) {
    double rho[3];
    huber->Evaluate(q.residuals[i] * q.residuals[i], rho);
    robust_sum += r.residuals[i] * r.residuals[i];
    loss_sum += rho[0];
    // d/d(theta_d) of 1/2 sum rho(r^2) = sum rho' r dr/dtheta.
    gradient += r.residuals[i] * r.jacobian_physical[i * kParams + 3];
    loss_gradient += rho[1] * q.residuals[i] * q.jacobian_physical[i * kParams + 3];
  }
  EXPECT_NEAR(robust_sum, loss_sum, 1e-9 * loss_sum);
  EXPECT_NEAR(gradient, loss_gradient, 1e-9 * std::abs(loss_gradient));
  EXPECT_GT(loss_sum, 0);
}

// The reduced cost (15 rows, ReducedRows) against the per-sample one on the same log, away from
// the truth and with a free delay's interpolation: the same cost, and the same Gauss-Newton
// matrix J'J and gradient J'r, which are all a least-squares solver and the covariance use.
TEST(identify_ReducedRows, SameCostNormalMatrixAndGradientAsEverySample) {
  const StageLog log = testing::Generated(Excitation::kRandomTriangles, 0.3, 4);
  const SampledSignal input(log.t_s, log.u_V);
  StageParams p;
  p.m_kg *= 1.1;
  p.alpha *= 0.9;
  const auto theta = Internal(p);
  for (bool with_delay : {false, true}) {
    // offset [um], drift [um/s], delay [ms] (0: the direct path), x0, v0, h0
    const double nuisance[kNuisance] = {0.01, 0.02, with_delay ? 0.05 : 0.0, 0.0, 0.0, 0.001};
    LogCostSpec spec{&input, &log.y_m, SimulationInput{&input, InitialStateKind::kRest, &kOptions},
                     with_delay, 7};
    const std::unique_ptr<ceres::CostFunction> full(kModel->MakeCost(spec));
    spec.reduced = true;
    const std::unique_ptr<ceres::CostFunction> reduced(kModel->MakeCost(spec));
    const size_t n = log.size(), rows = static_cast<size_t>(reduced->num_residuals());
    ASSERT_EQ(rows, size_t(kParams + kNuisance + 1));
    // A reduced cost streams its sample rows (SampleRows): every sample's, as the full one's.
    struct Collect : SampleRows {
      std::vector<double> rows;
      size_t next = 0;
      void Add(size_t i, const double* row, int columns) override {
        EXPECT_EQ(i, next++);
        rows.insert(rows.end(), row, row + columns);
      }
    } streamed;
    spec.rows = &streamed;
    const std::unique_ptr<ceres::CostFunction> streaming(kModel->MakeCost(spec));
    const Evaluated a = Evaluate(*full, theta.data(), nuisance, n, true);
    const Evaluated b = Evaluate(*streaming, theta.data(), nuisance, rows, true);
    ASSERT_EQ(streamed.rows.size(), n * size_t(kParams + kNuisance));
    for (size_t i = 0; i < n; ++i)
      for (int k = 0; k < kParams + kNuisance; ++k)
        ASSERT_EQ(streamed.rows[i * (kParams + kNuisance) + size_t(k)],
                  k < kParams ? a.jacobian_physical[i * kParams + size_t(k)]
                              : a.jacobian_nuisance[i * kNuisance + size_t(k - kParams)])
            << "sample " << i << ", column " << k;
    const Evaluated cost_only = Evaluate(*reduced, theta.data(), nuisance, rows, false);
    auto stacked = [](const Evaluated& e, size_t m) {
      Eigen::MatrixXd j(m, kParams + kNuisance + 1);
      for (size_t i = 0; i < m; ++i) {
        for (int k = 0; k < kParams; ++k) j(i, k) = e.jacobian_physical[i * kParams + k];
        for (int k = 0; k < kNuisance; ++k)
          j(i, kParams + k) = e.jacobian_nuisance[i * kNuisance + k];
        j(i, kParams + kNuisance) = e.residuals[i];
      }
      return j;
    };
    // [J r]'[J r] holds J'J, J'r and r'r.
    const Eigen::MatrixXd ja = stacked(a, n), jb = stacked(b, rows);
    const Eigen::MatrixXd gram_a = ja.transpose() * ja, gram_b = jb.transpose() * jb;
    EXPECT_LE((gram_a - gram_b).norm(), 1e-12 * gram_a.norm()) << "with_delay " << with_delay;
    const double sse = ja.col(kParams + kNuisance).squaredNorm();
    double sse_only = 0.0;
    for (double r : cost_only.residuals) sse_only += r * r;
    EXPECT_NEAR(sse_only, sse, 1e-12 * sse);
    EXPECT_GT(sse, 0.0);
  }
}

// A fit of the default free set (m, b, d, alpha, beta, gamma, the offset and h0): the reduction
// over those columns alone has the per-sample problem's J'J and J'r on them and zero
// elsewhere; and the cost keeps its last R only for the point it was evaluated at.
TEST(identify_ReducedRows, TheEstimatedColumnsAloneAndTheLastJacobianAtItsPointOnly) {
  const StageLog log = testing::Generated(Excitation::kRandomTriangles, 0.3, 4);
  const SampledSignal input(log.t_s, log.u_V);
  StageParams p;
  p.b_Ns_per_m *= 1.2;
  auto theta = Internal(p);
  const double nuisance[kNuisance] = {0.01, 0.0, 0.0, 0.0, 0.0, 0.001};
  LogCostSpec spec{&input, &log.y_m, SimulationInput{&input, InitialStateKind::kRest, &kOptions},
                   false, 0};
  //                 m     b     k      d     alpha beta  gamma n      x0     v0     h0
  spec.differentiated = {true, true, false, true, true, true, true, false, false, false, true};
  spec.base_free = {true, false, false};  // the offset; drift and delay fixed
  const std::unique_ptr<ceres::CostFunction> full(kModel->MakeCost(spec));
  spec.reduced = true;
  const std::unique_ptr<ceres::CostFunction> reduced(kModel->MakeCost(spec));
  const size_t n = log.size(), rows = static_cast<size_t>(reduced->num_residuals());
  const std::vector<int> active = {0, 1, 3, 4, 5, 6, kParams + kOffset, kParams + kNuisance - 1};
  auto stacked = [&](const Evaluated& e, size_t m) {
    Eigen::MatrixXd j(m, active.size() + 1);
    for (size_t i = 0; i < m; ++i) {
      for (size_t c = 0; c < active.size(); ++c)
        j(i, c) = active[c] < kParams ? e.jacobian_physical[i * kParams + active[c]]
                                      : e.jacobian_nuisance[i * kNuisance + active[c] - kParams];
      j(i, active.size()) = e.residuals[i];
    }
    return j;
  };
  const Evaluated a = Evaluate(*full, theta.data(), nuisance, n, true);
  const Evaluated b = Evaluate(*reduced, theta.data(), nuisance, rows, true);
  const Eigen::MatrixXd ja = stacked(a, n), jb = stacked(b, rows);
  const Eigen::MatrixXd gram_a = ja.transpose() * ja, gram_b = jb.transpose() * jb;
  EXPECT_LE((gram_a - gram_b).norm(), 1e-12 * gram_a.norm());
  for (size_t i = 0; i < rows; ++i)
    for (int k = 0; k < kParams + kNuisance; ++k)
      if (std::find(active.begin(), active.end(), k) == active.end())
        ASSERT_EQ(k < kParams ? b.jacobian_physical[i * kParams + k]
                              : b.jacobian_nuisance[i * kNuisance + k - kParams],
                  0.0)
            << "row " << i << ", column " << k;
  // Again at the same point: the kept R, exactly; at another point: a fresh cost's.
  const Evaluated again = Evaluate(*reduced, theta.data(), nuisance, rows, true);
  EXPECT_EQ(again.residuals, b.residuals);
  EXPECT_EQ(again.jacobian_physical, b.jacobian_physical);
  theta[PiezoStage::kAlpha] += 0.01;
  const Evaluated moved = Evaluate(*reduced, theta.data(), nuisance, rows, true);
  const std::unique_ptr<ceres::CostFunction> fresh(kModel->MakeCost(spec));
  const Evaluated expected = Evaluate(*fresh, theta.data(), nuisance, rows, true);
  EXPECT_EQ(moved.residuals, expected.residuals);
  EXPECT_EQ(moved.jacobian_physical, expected.jacobian_physical);
  EXPECT_NE(moved.residuals, b.residuals);
}

// The stage system's hysteresis from a step's anchor against the kernel's exact update, values
// and derivatives (in gain, beta, gamma and the anchor), on both sides of zero, for increments
// in the series' range, beyond it, and through zero against the motion.
TEST(identify_AnchoredHysteresis, AgreesWithTheExactUpdateAndItsDerivatives) {
  using J = ceres::Jet<double, 4>;
  const StageParams stage;
  const HysteresisCoefficients<J> c{J(stage.alpha * stage.d_m_per_V, 0), J(stage.beta_per_V, 1),
                                    J(stage.gamma_per_V, 2), 1.0};
  const double h_sat = HysteresisSaturation_m(stage);
  int crossings = 0;
  for (double fraction : {-0.9, -0.3, -1e-4, 0.0, 0.2, 0.8}) {
    const J h0(fraction * h_sat, 3);
    AnchoredHysteresis<J> anchored;
    anchored.Reset(c, h0);
    for (double du : {1e-6, -1e-6, 0.01, -0.01, 0.5, -0.5, 3.0, -3.0, 20.0, -20.0}) {
      const J exact = AdvanceHysteresis(c, h0, J(du));
      const J fast = anchored(du);
      const double scale = std::max(std::abs(exact.a), 1e-3 * h_sat);
      EXPECT_NEAR(fast.a, exact.a, 1e-13 * scale) << "h0 " << fraction << " h_sat, du " << du;
      for (int k = 0; k < 4; ++k)
        EXPECT_NEAR(fast.v[k], exact.v[k], 1e-11 * std::max(1.0, std::abs(exact.v[k])) + 1e-15)
            << "derivative " << k << ", h0 " << fraction << " h_sat, du " << du;
      crossings += (exact.a > 0) != (h0.a > 0) && h0.a != 0;
    }
  }
  EXPECT_GT(crossings, 2);  // the zero crossing was exercised
}

}  // namespace
}  // namespace pzt::identify

// The exponential collocation method (exponential_collocation.hpp) against independent truth:
// a closed form where the loop is linear, a tolerance-1e-12 Dormand-Prince integration where
// it is not, and finite differences for the Jet gradient.

#include "pzt/core/exponential_collocation.hpp"

#include <cmath>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "pzt/core/simulation.hpp"
#include "test_util.hpp"

namespace pzt {
namespace {

using testing::RelativelyNear;

SimulationOptions Method(IntegratorMethod method, double tolerance) {
  SimulationOptions o;
  o.integrator.method = method;
  o.integrator.relative_tolerance = o.integrator.absolute_tolerance = tolerance;
  return o;
}

SimulationResult Reference(const LoopSpec<double>& spec) {
  return SimulateLoop(spec, Method(IntegratorMethod::kDormandPrince45, 1e-12));
}

// Open loop, a step to 80 V at t = 0: the hysteresis starts at the step's voltage with h = 0
// and stays there, so m x'' + b x' + k x = k d u is linear and e = u - x / d has a closed form.
TEST(ExponentialCollocation, OpenLoopStepMatchesTheClosedForm) {
  const auto spec = testing::ThesisLoop(LoopMode::kOpenLoop, std::make_shared<StepSignal>(80.0));
  const auto r = SimulateLoop(spec, Method(IntegratorMethod::kExponentialCollocation, 1e-10));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.stats.method, IntegratorMethod::kExponentialCollocation);
  const StageParams& p = spec.plant;
  const double b = p.b_Ns_per_m / p.m_kg, k = p.k_N_per_m / p.m_kg;
  const double l1 = (-b + std::sqrt(b * b - 4 * k)) / 2, l2 = (-b - std::sqrt(b * b - 4 * k)) / 2;
  // e(t) = 80 (l2 e^{l1 t} - l1 e^{l2 t}) / (l2 - l1) > 0.
  const double iae = 80 * (l2 / l1 * std::expm1(l1) - l1 / l2 * std::expm1(l2)) / (l2 - l1);
  EXPECT_TRUE(RelativelyNear(r.indices.iae, iae, 1e-9)) << r.indices.iae << " vs " << iae;
  EXPECT_TRUE(RelativelyNear(
      r.final_x_m, p.d_m_per_V * 80 * (1 - (l2 * std::exp(l1) - l1 * std::exp(l2)) / (l2 - l1)),
      1e-9));
}

// The thesis' hybrid step converges to the reference as the tolerance tightens.
TEST(ExponentialCollocation, HybridStepConvergesToTheReference) {
  const auto spec = testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0));
  const auto reference = Reference(spec);
  double previous = 1.0;
  // Below ~1e-8 the error stops following the tolerance (an error floor of ~3e-8 relative
  // that the step's estimate does not see; docs/model.md#the-integrator).
  for (double tol : {1e-6, 1e-8}) {
    const auto r = SimulateLoop(spec, Method(IntegratorMethod::kExponentialCollocation, tol));
    ASSERT_TRUE(r.ok()) << tol;
    EXPECT_EQ(r.stats.method, IntegratorMethod::kExponentialCollocation);
    const double error = std::abs(r.indices.iae - reference.indices.iae) / reference.indices.iae;
    EXPECT_LT(error, 10 * tol) << tol;
    EXPECT_LE(error, previous) << tol;
    previous = error;
    EXPECT_TRUE(RelativelyNear(r.indices.ise, reference.indices.ise, 10 * tol)) << tol;
    EXPECT_TRUE(RelativelyNear(r.indices.itae, reference.indices.itae, 10 * tol)) << tol;
    EXPECT_TRUE(RelativelyNear(r.indices.itse, reference.indices.itse, 10 * tol)) << tol;
    EXPECT_TRUE(RelativelyNear(r.final_x_m, reference.final_x_m, 10 * tol)) << tol;
  }
}

// Stiff gains (the corner of the default box) cost the exact propagation nothing: the step
// count stays within twice the thesis gains', where Dormand-Prince needs ~2.7 times as many.
TEST(ExponentialCollocation, StiffGainsCostFewMoreSteps) {
  const auto thesis = testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0));
  const auto stiff = testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0),
                                         {300.0, 300.0, 0.1});
  const SimulationOptions o = Method(IntegratorMethod::kExponentialCollocation, 1e-7);
  const auto a = SimulateLoop(thesis, o), b = SimulateLoop(stiff, o);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT(b.stats.steps, 2 * a.stats.steps) << a.stats.steps << " " << b.stats.steps;
  const auto reference = Reference(stiff);
  EXPECT_TRUE(RelativelyNear(b.indices.iae, reference.indices.iae, 1e-6));
}

// A step inside the horizon is a breakpoint. After one the method's error does not follow the
// tolerance (measured 6e-6 relative at any tolerance), so such runs go to Dormand-Prince.
TEST(ExponentialCollocation, AStepInsideTheHorizonRunsDormandPrince) {
  const auto spec =
      testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(60.0, 0.25, 20.0));
  const auto r = SimulateLoop(spec, Method(IntegratorMethod::kExponentialCollocation, 1e-9));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.stats.method, IntegratorMethod::kDormandPrince45);
  EXPECT_TRUE(RelativelyNear(r.indices.iae, Reference(spec).indices.iae, 1e-7));
}

// The gradient with respect to the gains, through Jets, against central differences of
// tolerance-1e-12 runs: within 3e-4 relative at the default tolerance (1e-7). Tighter
// tolerances stop at step-too-small with Jets (the derivative parts' error near reversals).
TEST(ExponentialCollocation, GainGradientMatchesFiniteDifferences) {
  using J = ceres::Jet<double, 3>;
  const auto d = testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0));
  LoopSpec<J> spec;
  spec.plant = d.plant.Cast<J>();
  spec.model = d.model.Cast<J>();
  spec.gains = {J(d.gains.kp, 0), J(d.gains.ki, 1), J(d.gains.kd, 2)};
  spec.controller = d.controller;
  spec.reference = d.reference;
  spec.observer_gain = d.observer_gain;
  SimulationOptions o = Method(IntegratorMethod::kExponentialCollocation, 1e-7);
  const auto r = SimulateLoop(spec, o);
  ASSERT_TRUE(r.ok()) << IntegrationStatusName(r.stats.status) << " at " << r.stats.t_end_s
                      << " after " << r.stats.steps << " steps";
  EXPECT_EQ(r.stats.method, IntegratorMethod::kExponentialCollocation);
  const double gains[3] = {d.gains.kp, d.gains.ki, d.gains.kd};
  for (int j = 0; j < 3; ++j) {
    auto at = [&](double delta) {
      LoopSpec<double> s = d;
      double g[3] = {gains[0], gains[1], gains[2]};
      g[j] += delta;
      s.gains = {g[0], g[1], g[2]};
      return SimulateLoop(s, Method(IntegratorMethod::kDormandPrince45, 1e-12)).indices.itse;
    };
    const double step = 1e-4 * gains[j];
    const double difference = (at(step) - at(-step)) / (2 * step);
    EXPECT_TRUE(RelativelyNear(r.indices.itse.v[j], difference, 1e-3))
        << j << ": " << r.indices.itse.v[j] << " vs " << difference;
  }
}

// Where the loop is not affine apart from h, or a uniform output grid is asked for, expcol
// runs Dormand-Prince and says so.
TEST(ExponentialCollocation, FallsBackToDormandPrince) {
  const SimulationOptions expcol = Method(IntegratorMethod::kExponentialCollocation, 1e-7);
  auto limited = testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0));
  limited.controller.u_max_V = 150.0;
  EXPECT_EQ(SimulateLoop(limited, expcol).stats.method, IntegratorMethod::kDormandPrince45);
  const auto triangle =
      testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<TriangleSignal>(80.0, 1.0));
  EXPECT_EQ(SimulateLoop(triangle, expcol).stats.method, IntegratorMethod::kDormandPrince45);
  const auto step = testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0));
  SimulationOptions grid = expcol;
  grid.output.interval_s = 1e-3;
  EXPECT_EQ(SimulateLoop(step, grid).stats.method, IntegratorMethod::kDormandPrince45);
  EXPECT_EQ(SimulateLoop(step, expcol).stats.method, IntegratorMethod::kExponentialCollocation);
  EXPECT_EQ(SimulateLoop(step, SimulationOptions{}).stats.method,
            IntegratorMethod::kDormandPrince45);  // the default
}

// An unstable loop ends as diverged with finite indices, as with the other methods.
TEST(ExponentialCollocation, ReportsDivergence) {
  const auto spec =
      testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0), {-5.0, 0.0, 0.0});
  const auto r = SimulateLoop(spec, Method(IntegratorMethod::kExponentialCollocation, 1e-7));
  EXPECT_EQ(r.stats.method, IntegratorMethod::kExponentialCollocation);
  EXPECT_EQ(r.stats.status, IntegrationStatus::kDiverged);
  EXPECT_TRUE(std::isfinite(r.indices.iae));
}

}  // namespace
}  // namespace pzt

// The exponential collocation method (exponential_collocation.hpp) against independent truth:
// a closed form where the loop is linear, a tolerance-1e-12 Dormand-Prince integration where
// it is not, and finite differences for the Jet gradient.

#include "pzt/core/exponential_collocation.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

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

// d index / d gain j by central differences of tolerance-1e-12 runs.
double GainDerivative(const LoopSpec<double>& d, int j, IndexKind index) {
  const double gains[3] = {d.gains.kp, d.gains.ki, d.gains.kd};
  const double step = 1e-4 * std::max(gains[j], j == 2 ? 1e-3 : 1.0);
  auto at = [&](double delta) {
    LoopSpec<double> s = d;
    double shifted[3] = {gains[0], gains[1], gains[2]};
    shifted[j] += delta;
    s.gains = {shifted[0], shifted[1], shifted[2]};
    return Reference(s).indices[index];
  };
  return (at(step) - at(-step)) / (2 * step);
}

// Open loop, a step to 80 V at t = 0: the hysteresis starts at the step's voltage with h = 0
// and stays there, so m x'' + b x' + k x = k d u is linear and e = u - x / d has a closed form.
TEST(core_ExponentialCollocation, OpenLoopStepMatchesTheClosedForm) {
  const auto spec = testing::ThesisLoop(LoopMode::kOpenLoop, std::make_shared<StepSignal>(80.0));
  const auto r = SimulateLoop(spec, Method(IntegratorMethod::kExponentialCollocation, 1e-10));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.stats.method, IntegratorMethod::kExponentialCollocation);
  const StageParams& p = spec.plant;
  const double b = p.b_Ns_per_m / p.m_kg, k = p.k_N_per_m / p.m_kg;
  const double l1 = (-b + std::sqrt(b * b - 4 * k)) / 2, l2 = (-b - std::sqrt(b * b - 4 * k)) / 2;
  // e(t) = 80 (l2 e^{l1 t} - l1 e^{l2 t}) / (l2 - l1) > 0.
  const double iae = 80 * (l2 / l1 * std::expm1(l1) - l1 / l2 * std::expm1(l2)) / (l2 - l1);
  EXPECT_TRUE(RelativelyNear(r.indices[IndexKind::kIAE], iae, 1e-9))
      << r.indices[IndexKind::kIAE] << " vs " << iae;
  EXPECT_TRUE(RelativelyNear(
      r.final_x_m, p.d_m_per_V * 80 * (1 - (l2 * std::exp(l1) - l1 * std::exp(l2)) / (l2 - l1)),
      1e-9));
}

// The thesis' hybrid step, and steps inside the horizon (breakpoints where the applied voltage
// jumps and may turn back at once), converge to the reference as the tolerance tightens.
void ExpectConvergence(const LoopSpec<double>& spec) {
  const auto reference = Reference(spec);
  double previous = 1.0;
  for (double tol : {1e-6, 1e-8, 1e-10}) {
    const auto r = SimulateLoop(spec, Method(IntegratorMethod::kExponentialCollocation, tol));
    ASSERT_TRUE(r.ok()) << tol;
    EXPECT_EQ(r.stats.method, IntegratorMethod::kExponentialCollocation);
    // Down to an error floor of ~2e-8 relative (docs/model.md#the-integrator).
    const double bound = 10 * std::max(tol, 3e-9);
    const double error = std::abs(r.indices[IndexKind::kIAE] - reference.indices[IndexKind::kIAE]) /
                         reference.indices[IndexKind::kIAE];
    EXPECT_LT(error, bound) << tol;
    EXPECT_LE(error, std::max(previous, 3e-8)) << tol;
    previous = error;
    EXPECT_TRUE(
        RelativelyNear(r.indices[IndexKind::kISE], reference.indices[IndexKind::kISE], bound))
        << tol;
    EXPECT_TRUE(
        RelativelyNear(r.indices[IndexKind::kITAE], reference.indices[IndexKind::kITAE], bound))
        << tol;
    EXPECT_TRUE(
        RelativelyNear(r.indices[IndexKind::kITSE], reference.indices[IndexKind::kITSE], bound))
        << tol;
    EXPECT_TRUE(RelativelyNear(r.final_x_m, reference.final_x_m, bound)) << tol;
  }
}

TEST(core_ExponentialCollocation, HybridStepConvergesToTheReference) {
  ExpectConvergence(testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0)));
}

TEST(core_ExponentialCollocation, StepsInsideTheHorizonConvergeToTheReference) {
  ExpectConvergence(
      testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0, 0.25, 10.0)));
  ExpectConvergence(
      testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(60.0, 0.3137, 20.0)));
}

// Stages and gains the thesis did not use: every stage parameter scaled by 2^U(-1.5, 1.5),
// gains uniform over the default box, the model the thesis stage for a third of the cases
// (robust tuning's draws), steps at t = 0 and inside the horizon. Wherever the
// tolerance-1e-12 reference succeeds, expcol at the default tolerance succeeds, and its IAE
// and ITSE errors are below 1e-4 relative or within 3x Dormand-Prince's at the same tolerance
// (which on the hardest of these loops is itself 0.36 off). PZT_EXPCOL_SWEEP_CASES sets the
// number of cases (48; scripts/integrator_sweep.sh runs 400 and prints the summary).
TEST(core_ExponentialCollocation, RandomStagesAndGainsMatchTheReference) {
  const char* cases_env = std::getenv("PZT_EXPCOL_SWEEP_CASES");
  const int cases = cases_env ? std::atoi(cases_env) : 48;
  std::mt19937 rng(20261216);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto factor = [&] { return std::exp2(3.0 * unit(rng) - 1.5); };
  int compared = 0, beyond_1e5 = 0;
  double worst = 0.0, worst_dp45 = 0.0;
  long steps = 0, steps_dp45 = 0;
  for (int i = 0; i < cases; ++i) {
    LoopSpec<double> spec;
    spec.gains = {300 * unit(rng), 300 * unit(rng), 0.1 * unit(rng)};
    StageParams& p = spec.plant;
    p.m_kg *= factor(), p.b_Ns_per_m *= factor(), p.k_N_per_m *= factor();
    p.alpha *= factor(), p.beta_per_V *= factor(), p.gamma_per_V *= factor();
    spec.model = i % 3 == 0 ? StageParams{} : p;
    const double at = i % 2 ? 0.0 : 0.25 + 0.5 * unit(rng);
    spec.reference = std::make_shared<StepSignal>(80.0 * unit(rng) + 1.0, at, 40.0 * unit(rng));
    spec = PrepareLoopSpec(spec);
    const auto reference = Reference(spec);
    if (!reference.ok()) continue;  // a diverging loop: nothing to compare
    const auto r = SimulateLoop(spec, SimulationOptions{});
    const auto dp45 = SimulateLoop(spec, Method(IntegratorMethod::kDormandPrince45, 1e-7));
    ASSERT_TRUE(r.ok()) << "case " << i << ": " << IntegrationStatusName(r.stats.status);
    ASSERT_EQ(r.stats.method, IntegratorMethod::kExponentialCollocation);
    auto error = [&](const SimulationResult& x) {
      return std::max(
          std::abs(x.indices[IndexKind::kIAE] / reference.indices[IndexKind::kIAE] - 1),
          std::abs(x.indices[IndexKind::kITSE] / reference.indices[IndexKind::kITSE] - 1));
    };
    const double e = error(r), e_dp45 = error(dp45);
    EXPECT_TRUE(e < 1e-4 || e < 3 * e_dp45) << "case " << i << ": " << e << " vs " << e_dp45;
    if (e >= 1e-5)
      std::printf("case %d: error %.2g (dp45 %.2g), gains %.4g %.4g %.4g\n", i, e, e_dp45,
                  spec.gains.kp, spec.gains.ki, spec.gains.kd);
    ++compared, beyond_1e5 += e >= 1e-5;
    worst = std::max(worst, e), worst_dp45 = std::max(worst_dp45, e_dp45);
    steps += r.stats.steps, steps_dp45 += dp45.stats.steps;
  }
  EXPECT_GT(compared, cases / 2);
  std::printf(
      "expcol sweep: %d cases compared, %d with error >= 1e-5, worst %.2g (dp45 %.2g); "
      "steps %ld (dp45 %ld)\n",
      compared, beyond_1e5, worst, worst_dp45, steps, steps_dp45);
}

// Gain gradients on gains the thesis did not use: the thesis stage, gains uniform over the
// default box, steps at t = 0 and inside the horizon. At the default tolerance the Jet run
// succeeds, and its gradient of the IAE is within 2 % of central differences of
// tolerance-1e-12 runs (on the scale |gradient| + 1e-3 IAE / gain; Dormand-Prince's is printed).
// PZT_EXPCOL_GRADIENT_CASES sets the number of cases (6; `scripts/integrator_sweep.sh build
// 24 gradients` runs 24 and prints the summary).
TEST(core_ExponentialCollocation, JetGradientsOnRandomGainsMatchCentralDifferences) {
  using J = ceres::Jet<double, 3>;
  const char* cases_env = std::getenv("PZT_EXPCOL_GRADIENT_CASES");
  const int cases = cases_env ? std::atoi(cases_env) : 6;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int stayed = 0;
  double worst = 0.0, worst_dp45 = 0.0;
  long steps = 0, steps_double = 0;
  for (int i = 0; i < cases; ++i) {
    const PidGains g{300 * unit(rng), 300 * unit(rng), 0.1 * unit(rng)};
    const SignalPtr reference =
        i % 2 ? std::make_shared<StepSignal>(80.0) : std::make_shared<StepSignal>(80.0, 0.25, 10.0);
    const auto d = testing::ThesisLoop(LoopMode::kHybrid, reference, g);
    const LoopSpec<J> spec = LoopSpecWithGains<J>(d, {J(g.kp, 0), J(g.ki, 1), J(g.kd, 2)});
    const auto r = SimulateLoop(spec, SimulationOptions{});
    const auto dp45 = SimulateLoop(spec, Method(IntegratorMethod::kDormandPrince45, 1e-7));
    const auto value = SimulateLoop(d, SimulationOptions{});
    ASSERT_TRUE(r.ok()) << "case " << i << ": " << IntegrationStatusName(r.stats.status);
    stayed += r.stats.method == IntegratorMethod::kExponentialCollocation;
    const double gains[3] = {g.kp, g.ki, g.kd};
    for (int j = 0; j < 3; ++j) {
      const double difference = GainDerivative(d, j, IndexKind::kIAE);
      const double scale =
          std::abs(difference) + 1e-3 * value.indices[IndexKind::kIAE] / std::max(gains[j], 1e-3);
      const double error = std::abs(r.indices[IndexKind::kIAE].v[j] - difference) / scale;
      EXPECT_LT(error, 2e-2) << "case " << i << " gain " << j;
      worst = std::max(worst, error);
      worst_dp45 =
          std::max(worst_dp45, std::abs(dp45.indices[IndexKind::kIAE].v[j] - difference) / scale);
    }
    steps += r.stats.steps, steps_double += value.stats.steps;
  }
  std::printf(
      "gradient sweep: %d cases, %d stayed expcol, worst gradient error %.2g (dp45 %.2g); "
      "steps %ld (the double runs %ld)\n",
      cases, stayed, worst, worst_dp45, steps, steps_double);
}

// Stiff gains (the corner of the default box) cost the exact propagation nothing: the step
// count stays within twice the thesis gains', where Dormand-Prince needs ~2.7 times as many.
TEST(core_ExponentialCollocation, StiffGainsCostFewMoreSteps) {
  const auto thesis = testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0));
  const auto stiff = testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0),
                                         {300.0, 300.0, 0.1});
  const SimulationOptions o = Method(IntegratorMethod::kExponentialCollocation, 1e-7);
  const auto a = SimulateLoop(thesis, o), b = SimulateLoop(stiff, o);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT(b.stats.steps, 2 * a.stats.steps) << a.stats.steps << " " << b.stats.steps;
  const auto reference = Reference(stiff);
  EXPECT_TRUE(RelativelyNear(b.indices[IndexKind::kIAE], reference.indices[IndexKind::kIAE], 1e-6));
}

// With Jets (gradients for the gradient-based tuners) expcol runs too: the indices' |e| is
// integrated split at e = 0, so the jump of sgn(e) de/dp there costs no steps. The gradient with
// respect to the gains is that of the discrete solution; it matches central differences of
// tolerance-1e-12 runs to ~1e-4 at the default tolerance and converges with the tolerance.
TEST(core_ExponentialCollocation, WithJetsTheGainGradientMatchesCentralDifferences) {
  using J = ceres::Jet<double, 3>;
  const auto d = testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0));
  const LoopSpec<J> spec =
      LoopSpecWithGains<J>(d, {J(d.gains.kp, 0), J(d.gains.ki, 1), J(d.gains.kd, 2)});
  double difference[3];
  for (int j = 0; j < 3; ++j) difference[j] = GainDerivative(d, j, IndexKind::kITSE);
  for (const auto& [tolerance, gradient_error] : {std::pair{1e-7, 1e-3}, std::pair{1e-9, 3e-5}}) {
    const auto r = SimulateLoop(spec, Method(IntegratorMethod::kExponentialCollocation, tolerance));
    ASSERT_TRUE(r.ok()) << IntegrationStatusName(r.stats.status) << " at " << r.stats.t_end_s;
    EXPECT_EQ(r.stats.method, IntegratorMethod::kExponentialCollocation);
    for (int j = 0; j < 3; ++j)
      EXPECT_TRUE(RelativelyNear(r.indices[IndexKind::kITSE].v[j], difference[j], gradient_error))
          << tolerance << " gain " << j << ": " << r.indices[IndexKind::kITSE].v[j] << " vs "
          << difference[j];
  }
}

// Where the loop is not affine apart from h, or a uniform output grid is asked for, expcol
// runs Dormand-Prince and says so.
TEST(core_ExponentialCollocation, FallsBackToDormandPrince) {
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
            IntegratorMethod::kExponentialCollocation);  // the default
}

// An unstable loop ends as diverged with finite indices, as with the other methods.
TEST(core_ExponentialCollocation, ReportsDivergence) {
  const auto spec =
      testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0), {-5.0, 0.0, 0.0});
  const auto r = SimulateLoop(spec, Method(IntegratorMethod::kExponentialCollocation, 1e-7));
  EXPECT_EQ(r.stats.method, IntegratorMethod::kExponentialCollocation);
  EXPECT_EQ(r.stats.status, IntegrationStatus::kDiverged);
  EXPECT_TRUE(std::isfinite(r.indices[IndexKind::kIAE]));
}

}  // namespace
}  // namespace pzt

// The PID objective: gradients, penalties, constraints, against independent truth.

#include <cmath>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/thesis/thesis.hpp"
#include "pzt/tune/ipopt_tuner.hpp"
#include "pzt/tune/pid_problem.hpp"
#include "pzt/tune/tuner.hpp"
#include "tune_test_util.hpp"

namespace pzt::tune {
namespace {

PidProblem ThesisProblem(IndexKind index, double max_overshoot_pct = INFINITY) {
  PidObjectiveOptions o;
  o.index = index;
  o.max_overshoot_pct = max_overshoot_pct;
  return PidProblem(LoopSpec<double>{}, o);
}

TEST(tune_PidProblem, DefaultCostIsTheIndexOfTheThesisStep) {
  // Independent path: the core's own thesis run at the table 5.3 gains.
  for (const auto& row : ThesisStepTable()) {
    const PidProblem p = ThesisProblem(row.index);
    const double cost = p.Evaluate({row.gains.kp, row.gains.ki, row.gains.kd}, {});
    const StepRowResult reference = RunThesisStep(row.index, row.gains);
    // The thesis run samples a uniform grid, so it runs Dormand-Prince, 3.3e-6 off the
    // tolerance-1e-12 truth on the IAE row (the cost runs expcol: 4e-8).
    EXPECT_NEAR(cost, reference.indices.Get(row.index), 5e-6 * reference.indices.Get(row.index))
        << IndexName(row.index);
  }
}

TEST(tune_PidProblem, DefaultBoundsContainTheThesisGainsWithRoom) {
  const Bounds b = DefaultGainBounds();
  for (const auto& row : ThesisStepTable()) {
    const double g[3] = {row.gains.kp, row.gains.ki, row.gains.kd};
    for (int i = 0; i < 3; ++i) {
      EXPECT_GT(g[i], b.lower[i]);
      EXPECT_LT(g[i], 0.5 * b.upper[i]);
    }
  }
}

TEST(tune_PidProblem, AutodiffGradientMatchesCentralDifferences) {
  const PidProblem p = ThesisProblem(IndexKind::kITSEPlusAE);
  for (const std::vector<double>& x :
       {std::vector<double>{80.04, 79.12, 0.0251}, std::vector<double>{150.0, 150.0, 0.05},
        std::vector<double>{300.0, 300.0, 0.1}}) {
    double grad[3];
    EvaluationRequest r;
    r.gradient = grad;
    p.Evaluate(x, r);
    // Differences on a tight tolerance, so that the step-size noise of the adaptive
    // integrator stays below the difference quotient.
    PidObjectiveOptions tight;
    tight.index = IndexKind::kITSEPlusAE;
    tight.integrator.relative_tolerance = tight.integrator.absolute_tolerance = 1e-10;
    const PidProblem fine(LoopSpec<double>{}, tight);
    for (int i = 0; i < 3; ++i) {
      const double fd = testing::CentralDifference(fine, x, i);
      EXPECT_NEAR(grad[i], fd, 2e-2 * std::abs(fd) + 1e-12) << "component " << i;
    }
  }
}

TEST(tune_PidProblem, UnstableGainsGetTheFinitePenaltyWithoutNaN) {
  const PidProblem p(LoopSpec<double>{}, {}, {{-300.0, 0.0, -1.0}, {300.0, 300.0, 0.1}});
  // Kd below -b / k makes the s^2 coefficient negative: unstable.
  EXPECT_FALSE(p.LinearlyStable(80.0, 80.0, -0.5));
  EXPECT_EQ(p.Evaluate({80.0, 80.0, -0.5}, {}), kUnstableCost);
  // Kp < -1 with nothing else: the loop has positive feedback. Routh-Hurwitz says unstable,
  // and the simulation (run directly) diverges.
  EXPECT_FALSE(p.LinearlyStable(-2.0, 0.0, 0.0));
  LoopSpec<double> spec = p.Spec(0, {-2.0, 0.0, 0.0});
  SimulationOptions sim;
  sim.t_end_s = 1.0;
  sim.divergence_limit_m = 1e-3;
  EXPECT_FALSE(SimulateLoop(spec, sim).ok());
  double grad[3];
  EvaluationRequest r;
  r.gradient = grad;
  EXPECT_EQ(p.Evaluate({-2.0, 0.0, 0.0}, r), kUnstableCost);
  for (double g : grad) EXPECT_EQ(g, 0.0);
}

TEST(tune_PidProblem, OvershootConstraintAgreesWithStepInfo) {
  const PidProblem p = ThesisProblem(IndexKind::kISE, 5.0);
  const PidGains gains{113.3382, 80.2728, 0.0151};  // ITSE row: overshoot ~13 %
  const PidAnalysis a = p.Analyse(gains);
  const StepRowResult reference = RunThesisStep(IndexKind::kISE, gains);
  // Peak over accepted steps vs stepinfo on a 10 us grid, against d 80 V.
  const double stepinfo_pct = 100.0 * (reference.info.peak - 80 * 9.013e-7) / (80 * 9.013e-7);
  EXPECT_NEAR(a.overshoot_pct, stepinfo_pct, 0.05);
  double g[1];
  EvaluationRequest r;
  r.constraints = g;
  const double bare = p.Evaluate({gains.kp, gains.ki, gains.kd}, r);
  EXPECT_NEAR(g[0], a.overshoot_pct - 5.0, 1e-9);
  EXPECT_NEAR(p.Evaluate({gains.kp, gains.ki, gains.kd}, {}), bare * (1.0 + g[0]), 1e-12 * bare);
  ASSERT_FALSE(a.active.empty());
  EXPECT_EQ(a.active.back(), "max overshoot (violated)");
}

TEST(tune_PidProblem, VoltageLimitSaturatesAndIsReportedActive) {
  LoopSpec<double> base;
  base.controller.u_min_V = 0.0;
  base.controller.u_max_V = 150.0;
  const PidProblem p(base, {});
  const PidAnalysis a = p.Analyse({80.0, 80.0, 0.025});
  EXPECT_GT(a.saturated_fraction, 0.0);
  EXPECT_LE(a.u_max_seen_V, 150.0 + 1e-9);
  EXPECT_NE(a.active.front().find("u-limit"), std::string::npos);
  // Without the limit the same gains apply ~5000 V at t = 0 (docs/model.md#no-voltage-limit).
  EXPECT_GT(PidProblem(LoopSpec<double>{}, {}).Analyse({80.0, 80.0, 0.025}).u_max_seen_V, 1000);
}

TEST(tune_PidProblem, IpoptRespectsTheOvershootConstraint) {
  const PidProblem p = ThesisProblem(IndexKind::kISE, 2.0);
  TuneOptions o;
  o.max_evaluations = 300;
  o.initial_point = {80.0, 80.0, 0.025};
  const TuneResult r = Minimize(IpoptTuner(), p, o);
  const PidAnalysis a = p.Analyse({r.x[0], r.x[1], r.x[2]});
  EXPECT_LE(a.overshoot_pct, 2.0 + 1e-3) << r.BriefReport();
  // And it improves on its start.
  EXPECT_LT(r.value, p.Evaluate(o.initial_point, {}));
}

TEST(tune_PidProblem, PsoHistoryIsTheSameOnOneAndTwoThreads) {
  const PidProblem& p = testing::SmallPidProblem();
  TuneOptions o;
  o.seed = 3;
  o.max_evaluations = 200;
  const auto pso = CreateTuner("pso");
  const TuneResult one = Minimize(*pso, p, o);
  o.threads = 2;
  const TuneResult two = Minimize(*pso, p, o);
  ASSERT_EQ(one.history.size(), two.history.size());
  for (size_t i = 0; i < one.history.size(); ++i) {
    EXPECT_EQ(one.history[i].evaluations, two.history[i].evaluations);
    EXPECT_EQ(one.history[i].best, two.history[i].best);
  }
  EXPECT_EQ(one.x, two.x);
}

TEST(tune_PidProblem, InvalidOptionsNameTheField) {
  PidObjectiveOptions o;
  o.max_overshoot_pct = -1;
  try {
    PidProblem(LoopSpec<double>{}, o);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("max_overshoot_pct = -1"), std::string::npos);
  }
  EXPECT_THROW(ParseGainBounds("0:300,0:300"), InvalidArgument);
  EXPECT_THROW(ParseGainBounds("0:300,5:1,0:0.1"), InvalidArgument);
  EXPECT_EQ(ParseGainBounds("0:300,0:300,0:0.1").upper[2], 0.1);
}

}  // namespace
}  // namespace pzt::tune

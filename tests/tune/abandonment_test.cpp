// Early abandonment (TuneOptions::early_abandonment): a run stopped once its running index
// passes a bound, and a PSO that uses it, against the full runs as truth.

#include <cmath>
#include <limits>
#include <memory>

#include <gtest/gtest.h>

#include "pzt/core/signals.hpp"
#include "pzt/core/simulation.hpp"
#include "pzt/thesis/thesis.hpp"
#include "pzt/tune/pid_problem.hpp"
#include "pzt/tune/pso.hpp"
#include "pzt/tune/tuner.hpp"

namespace pzt::tune {
namespace {

// The thesis' hybrid loop on its 80 V step.
LoopSpec<double> ThesisLoop(const PidGains& gains) {
  LoopSpec<double> spec;
  spec.gains = gains;
  spec.reference = std::make_shared<StepSignal>(80.0);
  return PrepareLoopSpec(spec);
}

// The premise: every index only grows along a run, at every accepted step, on the thesis gains
// and on stiff ones (a decrease would make an abandoned run's bound wrong).
TEST(tune_EarlyAbandonment, RunningIndicesNeverDecrease) {
  for (const PidGains& gains :
       {PidGains{80.04, 79.12, 0.0251}, PidGains{900.0, 2000.0, 0.4}, PidGains{5.0, 2.0, 0.0}}) {
    SimulationOptions sim;  // the default integrator, every accepted step reported
    sim.output.every_step = true;
    using L = StageLoop<double>;
    L loop(ThesisLoop(gains));
    L::State state = loop.Initialize();
    Indices last;
    long decreases = 0, steps = 0;
    const auto result = Integrate(loop, state, 0.0, sim.t_end_s, sim.integrator, sim.output,
                                  [&](double, Side, const L::State& y) {
                                    const Indices now = L::IndicesOf(y);
                                    for (int slot = 0; slot < kIntegralIndexCount; ++slot)
                                      decreases += now.integral[slot] < last.integral[slot];
                                    last = now;
                                    ++steps;
                                  });
    EXPECT_EQ(result.status, IntegrationStatus::kSuccess);
    EXPECT_GT(steps, 10);
    EXPECT_EQ(decreases, 0) << "Kp " << gains.kp;
  }
}

TEST(tune_EarlyAbandonment, AnAbandonedRunStopsAboveItsBoundAndBelowTheFullRun) {
  const LoopSpec<double> spec = ThesisLoop({80.04, 79.12, 0.0251});
  SimulationOptions sim;
  const SimulationResult full = SimulateLoop(spec, sim);
  ASSERT_TRUE(full.ok());
  const double bound = 0.5 * full.indices[IndexKind::kIAE];
  sim.output.every_step = true;
  sim.abandonment.above_value = bound;
  const SimulationResult stopped = SimulateLoop(spec, sim);
  EXPECT_TRUE(stopped.abandoned);
  EXPECT_GT(stopped.indices[IndexKind::kIAE], bound);
  EXPECT_LE(stopped.indices[IndexKind::kIAE], full.indices[IndexKind::kIAE]);
  EXPECT_LT(stopped.stats.t_end_s, sim.t_end_s);
  // A bound above the full run's index never stops it, and changes nothing.
  sim.abandonment.above_value = 1.01 * full.indices[IndexKind::kIAE];
  const SimulationResult unstopped = SimulateLoop(spec, sim);
  EXPECT_FALSE(unstopped.abandoned);
  EXPECT_EQ(unstopped.indices[IndexKind::kIAE], full.indices[IndexKind::kIAE]);
}

TEST(tune_EarlyAbandonment, ThePidCostIsALowerBoundAboveTheBoundWhenAbandoned) {
  PidObjectiveOptions o;
  o.index = IndexKind::kITSEPlusAE;
  o.max_overshoot_pct = 5.0;  // a penalty factor >= 1 on top
  const PidProblem problem(LoopSpec<double>{}, o);
  const std::vector<double> x{300.0, 300.0, 0.1};
  const double full = problem.Evaluate(x, {});
  for (const double fraction : {0.1, 0.5, 0.9}) {
    bool abandoned = false;
    EvaluationRequest request;
    request.abandon_above = fraction * full;
    request.abandoned = &abandoned;
    const double bound = problem.Evaluate(x, request);
    EXPECT_TRUE(abandoned) << fraction;
    EXPECT_GT(bound, request.abandon_above);
    EXPECT_LE(bound, full);
  }
}

// The decisions are exact: the same swarm, best point, value and history with and without
// abandonment, on one and two threads, for the thesis' swarm and a box-initialised one.
TEST(tune_EarlyAbandonment, PsoDecisionsAreThoseOfFullEvaluations) {
  for (const char* init : {"thesis", "uniform"}) {
    PsoOptions pso = ThesisPsoOptions();
    pso.initialization = init;
    PidObjectiveOptions o;
    o.index = IndexKind::kIAE;
    const PidProblem problem(LoopSpec<double>{}, o);
    TuneOptions full_options;
    full_options.max_evaluations = 80;
    full_options.early_abandonment = false;
    const TuneResult full = Minimize(Pso(pso), problem, full_options);
    EXPECT_EQ(full.abandoned_evaluations, 0);
    for (const int threads : {1, 2}) {
      TuneOptions options = full_options;
      options.early_abandonment = true;
      options.threads = threads;
      const TuneResult r = Minimize(Pso(pso), problem, options);
      EXPECT_EQ(r.x, full.x) << init;
      EXPECT_EQ(r.value, full.value) << init;
      EXPECT_EQ(r.evaluations, full.evaluations);
      ASSERT_EQ(r.history.size(), full.history.size());
      for (size_t i = 0; i < r.history.size(); ++i) {
        EXPECT_EQ(r.history[i].evaluations, full.history[i].evaluations);
        EXPECT_EQ(r.history[i].best, full.history[i].best);
      }
      EXPECT_GT(r.abandoned_evaluations, 0) << init;
    }
  }
}

}  // namespace
}  // namespace pzt::tune

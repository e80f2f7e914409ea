// The wrapper every tuner goes through: counting, guards, limits, batches, callbacks.

#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/tune/pso.hpp"
#include "pzt/tune/tuner.hpp"
#include "support/thrown_message.hpp"

namespace pzt::tune {
namespace {

class NanEverySecond : public Problem {
 public:
  std::string name() const override { return "nan"; }
  const Bounds& bounds() const override { return bounds_; }
  double Evaluate(const std::vector<double>& x, const EvaluationRequest&) const override {
    return x[0] > 0 ? std::numeric_limits<double>::quiet_NaN() : x[0] * x[0];
  }

 private:
  Bounds bounds_{{-1.0}, {1.0}};
};

TEST(tune_Objective, NonFiniteValuesBecomeTheDocumentedPenalty) {
  const NanEverySecond p;
  Objective o(p, {}, {});
  EXPECT_EQ(o.Value({0.5}), kNonFinitePenalty);
  EXPECT_EQ(o.Value({-0.5}), 0.25);
  const TuneResult r = o.Finish(Termination::kIterations, 0, "");
  EXPECT_EQ(r.non_finite_evaluations, 1);
  EXPECT_EQ(r.value, 0.25);
  EXPECT_EQ(r.x, std::vector<double>{-0.5});
}

TEST(tune_Objective, CountsHistoryAndBudget) {
  const SphereProblem p(1, 5.0);
  TuneOptions options;
  options.max_evaluations = 3;
  Objective o(p, options, {});
  const double c = p.known_minimum()[0];
  o.Value({c + 2});
  o.Value({c + 3});  // worse: no history point
  o.Value({c + 1});
  EXPECT_TRUE(o.stopped());
  EXPECT_EQ(o.stop_reason(), Termination::kBudget);
  EXPECT_THROW(o.Value({c}), StopRequested);
  const TuneResult r = o.Finish(Termination::kIterations, 0, "");
  ASSERT_EQ(r.history.size(), 2u);
  EXPECT_EQ(r.history[0].evaluations, 1);
  EXPECT_EQ(r.history[0].best, 4.0);
  EXPECT_EQ(r.history[1].evaluations, 3);
  EXPECT_EQ(r.history[1].best, 1.0);
  EXPECT_EQ(r.termination, Termination::kBudget);
}

TEST(tune_Objective, BatchStopsAtTheBudgetAndClampsIntoTheBounds) {
  const SphereProblem p(1, 5.0);
  TuneOptions options;
  options.max_evaluations = 2;
  options.threads = 2;
  Objective o(p, options, {});
  const std::vector<double> v = o.Batch({100.0, -100.0, 0.0});
  const double c = p.known_minimum()[0];
  EXPECT_EQ(v[0], (5.0 - c) * (5.0 - c));  // clamped to the upper bound
  EXPECT_EQ(v[1], (-5.0 - c) * (-5.0 - c));
  EXPECT_TRUE(std::isinf(v[2]));  // beyond the budget: not evaluated
  EXPECT_EQ(o.evaluations(), 2);
}

TEST(tune_Objective, TargetStopsTheRun) {
  const SphereProblem p(2);
  TuneOptions options;
  options.max_evaluations = 100000;
  options.target = 1e-2;
  PsoOptions pso;
  pso.iterations = 5000;
  const TuneResult r = Minimize(Pso(pso), p, options);
  EXPECT_EQ(r.termination, Termination::kTarget);
  EXPECT_LE(r.value, 1e-2);
  EXPECT_LT(r.evaluations, 100000);
}

TEST(tune_Objective, TimeLimitStopsTheRun) {
  class Slow : public SphereProblem {
   public:
    double Evaluate(const std::vector<double>& x, const EvaluationRequest& r) const override {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      return SphereProblem::Evaluate(x, r);
    }
  } p;
  TuneOptions options;
  options.max_evaluations = 100000;
  options.time_limit_s = 0.05;
  const TuneResult r = Minimize(*CreateTuner("nlopt:LN_NELDERMEAD"), p, options);
  EXPECT_EQ(r.termination, Termination::kTimeLimit) << r.BriefReport();
  EXPECT_LT(r.evaluations, 100);  // 2 ms each: about 25 fit in 50 ms
}

TEST(tune_Objective, FiniteDifferenceGradientsAreCountedAndAccurate) {
  class NoGradient : public SphereProblem {
   public:
    bool provides_gradient() const override { return false; }
  } p;
  Objective o(p, {}, {});
  std::vector<double> g;
  const std::vector<double> x = {1.0, 2.0, -1.0};
  o.ValueAndGradient(x, &g);
  EXPECT_EQ(o.evaluations(), 7);  // 2 n + 1
  const auto c = p.known_minimum();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(g[i], 2 * (x[i] - c[i]), 1e-6);
}

TEST(tune_Callbacks, PlateauStopEndsARunThatNoLongerImproves) {
  const SphereProblem p(2);
  TuneOptions options;
  options.max_evaluations = 20000;
  PsoOptions pso;
  pso.iterations = 1000;
  PlateauStop plateau(200, 1e-3);
  const TuneResult r = Minimize(Pso(pso), p, options, {&plateau});
  EXPECT_EQ(r.termination, Termination::kCallbackStop);
  EXPECT_LT(r.evaluations, 20000);
}

TEST(tune_Callbacks, ProgressBarStaysSilentOnShortRuns) {
  const SphereProblem p(2);
  std::ostringstream out;
  ProgressBar bar(out, 1.0);
  Minimize(Pso(), p, {}, {&bar});
  EXPECT_TRUE(out.str().empty());
  ProgressBar eager(out, 0.0, 0.0);
  Minimize(Pso(), p, {}, {&eager});
  EXPECT_NE(out.str().find("evaluations"), std::string::npos);
}

TEST(tune_Registry, UnknownNamesListTheValidOnes) {
  using test_support::MessageOf;
  const std::string tuner = MessageOf<InvalidArgument>([] { CreateTuner("annealing"); });
  EXPECT_NE(tuner.find("pso"), std::string::npos) << tuner;
  EXPECT_NE(tuner.find("nlopt:ALGO"), std::string::npos) << tuner;
  const std::string algorithm = MessageOf<InvalidArgument>([] { CreateTuner("nlopt:LN_NOPE"); });
  EXPECT_NE(algorithm.find("LN_NOPE"), std::string::npos) << algorithm;
  EXPECT_NE(algorithm.find("GN_DIRECT_L"), std::string::npos) << algorithm;
}

TEST(tune_Pso, ZeroUpdatesEvaluatesOnlyTheInitialSwarmAndThesisInitStaysNearZero) {
  const SphereProblem p(3, 5.0);
  PsoOptions o = ThesisPsoOptions();
  o.iterations = 1;
  TuneOptions options;
  const TuneResult r = Minimize(Pso(o), p, options);
  EXPECT_EQ(r.evaluations, 4);
  EXPECT_GE(r.x[0], 0.0);
  EXPECT_LE(r.x[0], 1.0);
  EXPECT_LE(r.x[2], 0.01);
  EXPECT_EQ(Minimize(Pso(ThesisPsoOptions()), p, options).evaluations, 80);  // 4 x 20
}

}  // namespace
}  // namespace pzt::tune

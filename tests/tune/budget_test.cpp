// Budgets are honoured: a tuner created for a budget sizes its own loop (TunerInfo::make) so
// that the budget ends the run after exactly that many evaluations, and a shorter loop given
// by hand ends it earlier by the tuner's documented rule, reported as such.

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/tune/tuner.hpp"

namespace pzt::tune {
namespace {

TuneResult RunWithBudget(const std::string& tuner, long budget, const Parameters& params = {}) {
  const RosenbrockProblem problem(2);
  TuneOptions o;
  o.max_evaluations = budget;
  o.seed = 11;
  return Minimize(*CreateTuner(tuner, params, budget), problem, o);
}

class tune_Budget : public ::testing::TestWithParam<std::tuple<std::string, long>> {};

TEST_P(tune_Budget, PopulationTunersUseExactlyTheBudget) {
  const auto& [tuner, budget] = GetParam();
  const TuneResult r = RunWithBudget(tuner, budget);
  EXPECT_EQ(r.evaluations, budget) << r.BriefReport();
  EXPECT_EQ(r.termination, Termination::kBudget) << r.BriefReport();
  ASSERT_FALSE(r.history.empty());
  EXPECT_LE(r.history.back().evaluations, budget);
}

INSTANTIATE_TEST_SUITE_P(tune, tune_Budget,
                         ::testing::Combine(::testing::Values("pso", "ga"),
                                            ::testing::Values(1500L, 2500L)),
                         [](const auto& info) {
                           return std::get<0>(info.param) + "_" +
                                  std::to_string(std::get<1>(info.param));
                         });

TEST(tune_Budget, TheSizedLoopLengthsFollowTheDocumentedRule) {
  // PSO: the initial swarm is the first iteration; 1500 / 20 = 75.
  EXPECT_EQ(TunerParameterValues("pso", {}, 1500).at("iterations"), "75");
  EXPECT_EQ(TunerParameterValues("pso", {}, 1510).at("iterations"), "76");
  // GA: 40 + (generations - 1) 38 >= 1500 -> 1 + ceil(1460 / 38) = 40.
  EXPECT_EQ(TunerParameterValues("ga", {}, 1500).at("generations"), "40");
  EXPECT_EQ(TunerParameterValues("ga", {}, 2500).at("generations"), "66");
  // Without a budget, the defaults.
  EXPECT_EQ(TunerParameterValues("pso").at("iterations"), "50");
  Parameters bigger;
  bigger.Set("swarm_size", "50");
  EXPECT_EQ(TunerParameterValues("pso", bigger, 2500).at("iterations"), "50");
}

TEST(tune_Budget, AGivenShorterLoopEndsTheRunEarlierAndSaysSo) {
  Parameters p;
  p.Set("iterations", "10");
  const TuneResult pso = RunWithBudget("pso", 1500, p);
  EXPECT_EQ(pso.evaluations, 20 * 10);
  EXPECT_EQ(pso.termination, Termination::kIterations);
  Parameters g;
  g.Set("generations", "5");
  const TuneResult ga = RunWithBudget("ga", 1500, g);
  EXPECT_EQ(ga.evaluations, 40 + 4 * 38);
  EXPECT_EQ(ga.termination, Termination::kIterations);
}

TEST(tune_Budget, EveryTunerDocumentsItsBudgetRule) {
  for (const auto& info : TunerRegistry()) {
    EXPECT_FALSE(info.budget_rule.empty()) << info.name;
    EXPECT_FALSE(info.summary.empty()) << info.name;
  }
}

// Hyperparameters are read whole, like every number pzt takes: "40x" was swarm 40 and "1e400"
// an infinite inertia before the strict readers.
TEST(tune_Parameters, ValuesAreWholeFiniteNumbers) {
  for (const char* bad : {"swarm_size=40x", "swarm_size=99999999999999999999",
                          "inertia_start=1e400", "inertia_start=nan", "inertia_start= 0.9"}) {
    Parameters p = Parameters::Parse(bad);
    EXPECT_THROW(CreateTuner("pso", p, 1000), InvalidArgument) << bad;
  }
  EXPECT_NO_THROW(CreateTuner("pso", Parameters::Parse("swarm_size=40,inertia_start=0.9"), 1000));
}

}  // namespace
}  // namespace pzt::tune

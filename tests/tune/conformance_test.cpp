// Every registered tuner runs through the same battery (test names tune/Conformance.*/NAME): known
// optima, determinism across thread counts, budgets and bounds respected, invalid hyperparameters
// rejected by name, and exceptions from inside the objective reaching the caller.

#include <atomic>
#include <stdexcept>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/tune/tuner.hpp"
#include "tune_test_util.hpp"

namespace pzt::tune {

// gtest names a failing case by its tuner (ADL finds this beside ConformanceCase).
void PrintTo(const ConformanceCase& c, std::ostream* os) { *os << c.name; }

namespace {

// Every conformance case of every registered tuner, with the allowances its TunerInfo gives.
std::vector<ConformanceCase> AllConformanceCases() {
  std::vector<ConformanceCase> cases;
  for (const auto& info : TunerRegistry())
    cases.insert(cases.end(), info.conformance.begin(), info.conformance.end());
  return cases;
}

class tune_Conformance : public ::testing::TestWithParam<ConformanceCase> {
 protected:
  const std::string& Name() const { return GetParam().name; }
  // "Within its budget": the case's budget_factor times the test's.
  static long BudgetFor(long budget) { return GetParam().budget_factor * budget; }
  // Within 1 % of the optimum, or optimum_gap_factor times that for a case that allows more.
  static ::testing::AssertionResult NearOptimum(double value, double optimum, double floor) {
    const double factor = GetParam().optimum_gap_factor;
    if (factor != 1.0)
      return testing::WithinOnePercent(optimum + (value - optimum) / factor, optimum, floor);
    return testing::WithinOnePercent(value, optimum, floor);
  }
  std::unique_ptr<Tuner> Make(long budget) const { return CreateTuner(Name(), {}, budget); }
  TuneResult Run(const Problem& problem, long budget, std::vector<double> start = {},
                 int threads = 1, std::uint64_t seed = 7) const {
    budget = BudgetFor(budget);
    TuneOptions o;
    o.max_evaluations = budget;
    o.seed = seed;
    o.threads = threads;
    const auto tuner = Make(budget);
    if (!tuner->is_global()) o.initial_point = std::move(start);
    return Minimize(*tuner, problem, o);
  }
};

TEST_P(tune_Conformance, Sphere) {
  const SphereProblem sphere(3);
  // A good start for the local tuners: one unit from the minimum in every coordinate.
  std::vector<double> start = sphere.known_minimum();
  for (double& v : start) v += 1.0;
  const TuneResult r = Run(sphere, 4000, start);
  EXPECT_TRUE(NearOptimum(r.value, 0.0, 1.0)) << r.BriefReport();
  EXPECT_LE(r.evaluations, BudgetFor(4000));
}

TEST_P(tune_Conformance, Rosenbrock) {
  const RosenbrockProblem rosenbrock(2);
  const TuneResult r = Run(rosenbrock, 6000, {0.5, 0.5});
  EXPECT_TRUE(NearOptimum(r.value, 0.0, 1.0)) << r.BriefReport();
}

TEST_P(tune_Conformance, SmallPidProblem) {
  const auto& optimum = testing::SmallPidOptimum();
  // Local tuners start where a designer would: moderate gains near the thesis' ratios.
  const TuneResult r = Run(testing::SmallPidProblem(), 800, {150.0, 30.0, 0.03}, 2);
  EXPECT_TRUE(NearOptimum(r.value, optimum.value, 0.0))
      << r.BriefReport() << " at Kp " << r.x[0] << " Ki " << r.x[1] << " Kd " << r.x[2]
      << "; optimum at Kp " << optimum.x[0] << " Ki " << optimum.x[1] << " Kd " << optimum.x[2];
  EXPECT_TRUE(testing::SmallPidProblem().bounds().Contains(r.x));
}

TEST_P(tune_Conformance, SameSeedSameHistoryForOneAndTwoThreads) {
  const RosenbrockProblem rosenbrock(3);
  const TuneResult one = Run(rosenbrock, 600, {0.0, 0.0, 0.0}, 1, 42);
  const TuneResult two = Run(rosenbrock, 600, {0.0, 0.0, 0.0}, 2, 42);
  ASSERT_EQ(one.history.size(), two.history.size());
  for (size_t i = 0; i < one.history.size(); ++i) {
    EXPECT_EQ(one.history[i].evaluations, two.history[i].evaluations) << "point " << i;
    EXPECT_EQ(one.history[i].best, two.history[i].best) << "point " << i;
  }
  EXPECT_EQ(one.x, two.x);
}

// Counts evaluations itself and records whether any point left the box.
class Watched : public Problem {
 public:
  explicit Watched(long throw_at = -1) : throw_at_(throw_at) {}
  std::string name() const override { return "watched"; }
  const Bounds& bounds() const override { return inner_.bounds(); }
  double Evaluate(const std::vector<double>& x, const EvaluationRequest& r) const override {
    const long n = ++count;
    if (!inner_.bounds().Contains(x)) outside = true;
    if (n == throw_at_) throw std::runtime_error("boom from inside the objective");
    return inner_.Evaluate(x, r);
  }
  bool provides_gradient() const override { return true; }
  mutable std::atomic<long> count{0};
  mutable std::atomic<bool> outside{false};

 private:
  SphereProblem inner_{3};
  long throw_at_;
};

TEST_P(tune_Conformance, BudgetAndBoundsAreRespected) {
  const Watched problem;
  const TuneResult r = Run(problem, 150, {4.0, -4.0, 4.0});
  EXPECT_LE(r.evaluations, BudgetFor(150));
  EXPECT_EQ(r.evaluations, problem.count.load());
  EXPECT_FALSE(problem.outside.load());
}

TEST_P(tune_Conformance, ExceptionsInsideTheObjectiveReachTheCaller) {
  const Watched problem(2);
  EXPECT_THROW(Run(problem, 500, {1.0, 1.0, 1.0}), std::runtime_error);
}

TEST_P(tune_Conformance, InvalidHyperparametersAreRejectedByName) {
  const std::vector<std::string> keys = TunerParameterNames(Name());
  EXPECT_FALSE(keys.empty());
  for (const auto& key : keys) {
    Parameters p;
    p.Set(key, "not-a-value");
    try {
      CreateTuner(Name(), p);
      ADD_FAILURE() << Name() << " accepted " << key << " = not-a-value";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
  Parameters unknown;
  unknown.Set("no_such_option", "1");
  EXPECT_THROW(CreateTuner(Name(), unknown), InvalidArgument);
}

TEST_P(tune_Conformance, InvalidCommonOptionsAreRejectedByName) {
  const SphereProblem sphere(3);
  TuneOptions o;
  o.max_evaluations = -1;
  try {
    Minimize(*Make(100), sphere, o);
    ADD_FAILURE() << "max_evaluations = -1 accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("max_evaluations = -1"), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(tune, tune_Conformance, ::testing::ValuesIn(AllConformanceCases()),
                         [](const ::testing::TestParamInfo<ConformanceCase>& info) {
                           std::string name = info.param.name;
                           for (char& c : name)
                             if (c == ':') c = '_';
                           return name;
                         });

}  // namespace
}  // namespace pzt::tune

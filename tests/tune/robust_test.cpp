// Robust tuning: the plant draw against the distribution it claims (lognormal with the fit's
// relative standard errors and correlation), the statistics on known numbers, and a robust
// problem whose members are known.

#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/tune/robust_problem.hpp"
#include "pzt/tune/sampled_pid_problem.hpp"
#include "pzt/tune/tuner.hpp"

namespace pzt::tune {
namespace {

PlantDistribution TwoParameters(double correlation) {
  PlantDistribution d;
  d.names = {"m", "gamma"};
  d.std_error = {0.3 * d.nominal.m_kg, 0.004};
  d.correlation.resize(2, 2);
  d.correlation << 1.0, correlation, correlation, 1.0;
  return d;
}

TEST(tune_Robust, DrawFollowsTheFitsDistribution) {
  const PlantDistribution d = TwoParameters(0.8);
  const int n = 4000;
  const std::vector<StageParams> plants = d.Draw(n, 7);
  ASSERT_EQ(plants.size(), static_cast<size_t>(n));
  std::vector<double> log_m, gamma;
  for (const auto& p : plants) {
    ASSERT_GT(p.m_kg, 0.0);
    log_m.push_back(std::log(p.m_kg / d.nominal.m_kg));
    gamma.push_back(p.gamma_per_V - d.nominal.gamma_per_V);
    EXPECT_EQ(p.b_Ns_per_m, d.nominal.b_Ns_per_m);  // no standard error: kept
  }
  const auto mean = [](const std::vector<double>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  };
  const double mx = mean(log_m), my = mean(gamma);
  double sxx = 0, syy = 0, sxy = 0;
  for (int i = 0; i < n; ++i) {
    sxx += (log_m[i] - mx) * (log_m[i] - mx);
    syy += (gamma[i] - my) * (gamma[i] - my);
    sxy += (log_m[i] - mx) * (gamma[i] - my);
  }
  const double sx = std::sqrt(sxx / (n - 1)), sy = std::sqrt(syy / (n - 1));
  // Log coordinates for m (relative error 0.3), plain ones for gamma; 4 standard errors.
  EXPECT_NEAR(mx, 0.0, 4 * 0.3 / std::sqrt(n));
  EXPECT_NEAR(sx, 0.3, 4 * 0.3 / std::sqrt(2.0 * n));
  EXPECT_NEAR(my, 0.0, 4 * 0.004 / std::sqrt(n));
  EXPECT_NEAR(sy, 0.004, 4 * 0.004 / std::sqrt(2.0 * n));
  EXPECT_NEAR(sxy / std::sqrt(sxx * syy), 0.8, 4 * (1 - 0.64) / std::sqrt(n));
}

TEST(tune_Robust, DrawIsDeterministicPerSeedAndRedrawsInvalidStages) {
  PlantDistribution d = TwoParameters(0.0);
  const auto a = d.Draw(5, 3), b = d.Draw(5, 3), c = d.Draw(5, 4);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(a[i].m_kg, b[i].m_kg);
    EXPECT_EQ(a[i].gamma_per_V, b[i].gamma_per_V);
    EXPECT_NE(a[i].m_kg, c[i].m_kg);
  }
  // gamma's spread reaches below -beta often: every returned stage still has beta + gamma > 0.
  d.std_error[1] = 0.05;
  for (const auto& p : d.Draw(200, 5)) EXPECT_GT(p.beta_per_V + p.gamma_per_V, 0.0);
}

TEST(tune_Robust, StatisticsOfKnownCosts) {
  const std::vector<double> costs = {4, 1, 3, 10, 2};
  EXPECT_DOUBLE_EQ(RobustStatistic::Parse("mean").Of(costs), 4.0);
  EXPECT_DOUBLE_EQ(RobustStatistic::Parse("worst").Of(costs), 10.0);
  EXPECT_DOUBLE_EQ(RobustStatistic::Parse("cvar:0.4").Of(costs), 7.0);  // mean of 10 and 4
  EXPECT_DOUBLE_EQ(RobustStatistic::Parse("cvar:0.01").Of(costs), 10.0);
  EXPECT_DOUBLE_EQ(RobustStatistic::Parse("cvar:1").Of(costs), 4.0);
  EXPECT_EQ(RobustStatistic::Parse("cvar:0.25").Name(), "cvar:0.25");
  for (const char* bad : {"median", "cvar:0", "cvar:1.5", "cvar:x", "cvar:"})
    EXPECT_THROW(RobustStatistic::Parse(bad), InvalidArgument) << bad;
}

// f = (x - m)^2 on [0, 10]: the member of a plant with mass m has its minimum at m.
class MassSquare : public Problem {
 public:
  explicit MassSquare(double m) : m_(m), bounds_{{0.0}, {10.0}} {}
  std::string name() const override { return "mass-square"; }
  const Bounds& bounds() const override { return bounds_; }
  double Evaluate(const std::vector<double>& x, const EvaluationRequest&) const override {
    return (x[0] - m_) * (x[0] - m_);
  }

 private:
  double m_;
  Bounds bounds_;
};

TEST(tune_Robust, ProblemMinimisesTheStatisticOverTheDrawnPlants) {
  const PlantDistribution d = TwoParameters(0.0);
  const PlantProblemFactory factory = [](const StageParams& p) {
    return std::make_unique<MassSquare>(p.m_kg);
  };
  RobustOptions o;
  o.plants = 9;
  o.seed = 11;
  o.statistic = RobustStatistic::Parse("worst");
  const RobustProblem worst(d, o, factory);
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& p : worst.plants()) lo = std::min(lo, p.m_kg), hi = std::max(hi, p.m_kg);
  // The worst case of (x - m_i)^2 is smallest half-way between the extreme masses.
  EXPECT_NEAR(worst.Evaluate({0.5 * (lo + hi)}, {}), 0.25 * (hi - lo) * (hi - lo), 1e-12);
  o.statistic = RobustStatistic::Parse("mean");
  const RobustProblem mean(d, o, factory);
  double sum = 0;
  for (const auto& p : mean.plants()) sum += p.m_kg;
  TuneOptions t;
  t.max_evaluations = 400;
  t.seed = 2;
  const auto tuner = CreateTuner("pso", {}, t.max_evaluations);
  const TuneResult one = Minimize(*tuner, mean, t);
  EXPECT_NEAR(one.x[0], sum / 9, 1e-3);  // the mean of (x - m_i)^2 is smallest at mean m
  t.threads = 2;
  const TuneResult two = Minimize(*tuner, mean, t);
  EXPECT_EQ(one.x, two.x);
  EXPECT_EQ(one.value, two.value);
  o.statistic = RobustStatistic::Parse("nominal");
  EXPECT_DOUBLE_EQ(RobustProblem(d, o, factory).Evaluate({2.0}, {}),
                   (2.0 - d.nominal.m_kg) * (2.0 - d.nominal.m_kg));
}

TEST(tune_Robust, FitWithoutUncertaintyIsRefusedNamingTheFile) {
  nlohmann::json fit = {{"parameters", {{"m", 2.0}}}, {"std_error", nullptr}};
  try {
    PlantDistribution::FromFitJson(fit, "fit.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fit.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("std_error"), std::string::npos) << e.what();
  }
  fit["std_error"] = {{"m", 0.1}, {"offset[0]", 1e-9}};
  fit["correlation_order"] = {"m", "offset[0]"};
  fit["correlation"] = {{1.0, 0.5}, {0.5, 1.0}};
  const PlantDistribution d = PlantDistribution::FromFitJson(fit, "fit.json");
  EXPECT_EQ(d.names, std::vector<std::string>{"m"});  // nuisances are not the plant's
  EXPECT_EQ(d.nominal.m_kg, 2.0);
  EXPECT_FALSE(d.conditional);
}

TEST(tune_Robust, WithheldIntervalsAreDrawnFromTheConditionalOnesAndSaySo) {
  // A fit that does not explain its log reports no intervals and keeps the ones that assume
  // the model right apart (identify's fit.json); the draw uses those and is marked.
  nlohmann::json fit = {{"parameters", {{"m", 2.0}}},
                        {"std_error", nullptr},
                        {"correlation", nullptr},
                        {"correlation_order", {"m"}},
                        {"intervals_withheld", true}};
  fit["conditional_uncertainty"] = {{"std_error", {{"m", 0.25}}}, {"correlation", {{1.0}}}};
  const PlantDistribution d = PlantDistribution::FromFitJson(fit, "fit.json");
  EXPECT_TRUE(d.conditional);
  ASSERT_EQ(d.std_error.size(), 1u);
  EXPECT_EQ(d.std_error[0], 0.25);
}

// The sensor in front of a sampled law: quantised to multiples of the step, noise of the
// stated RMS around the true x, the same sequence for the same seed.
TEST(tune_Sensor, MeasurementIsNoisyQuantisedAndReproducible) {
  std::vector<double> seen;
  const SampledController law = [&](double, double, double y) {
    seen.push_back(y);
    return 0.0;
  };
  SensorOptions sensor{2e-8, 1e-9, 5};
  SampledController measured = WithSensor(law, sensor, 5);
  const double x = 3.3333e-6;
  const int n = 20000;
  for (int i = 0; i < n; ++i) measured(i * 1e-4, 0.0, x);
  double sum = 0, sum2 = 0;
  for (double y : seen) {
    EXPECT_NEAR(y / 1e-9, std::round(y / 1e-9), 1e-6);
    sum += y - x;
    sum2 += (y - x) * (y - x);
  }
  // Quantisation adds a uniform error of variance q^2 / 12 to the noise's.
  const double rms = std::sqrt(sum2 / n), expected = std::sqrt(4e-16 + 1e-18 / 12);
  EXPECT_NEAR(rms, expected, 4 * expected / std::sqrt(2.0 * n));
  EXPECT_NEAR(sum / n, 0.0, 4 * expected / std::sqrt(n));
  std::vector<double> first = seen;
  seen.clear();
  SampledController again = WithSensor(law, sensor, 5);
  for (int i = 0; i < n; ++i) again(i * 1e-4, 0.0, x);
  EXPECT_EQ(first, seen);
  EXPECT_THROW((SensorOptions{-1.0, 0.0, 1}.Validate()), InvalidArgument);
}

}  // namespace
}  // namespace pzt::tune

// The white-noise test that lets the default start's fit skip the global search, on residuals
// of known make-up: white noise alone, and white noise plus a smooth model error.

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "pzt/identify/diagnostics.hpp"
#include "pzt/identify/identify.hpp"

namespace pzt::identify {
namespace {

// A LogFit of `residual` as Identify scores one.
LogFit Scored(const std::vector<double>& residual) {
  LogFit f;
  double sse = 0;
  for (double r : residual) sse += r * r;
  f.samples = f.fitted_samples = residual.size();
  f.rmse_m = std::sqrt(sse / double(residual.size()));
  f.noise_m = EstimateNoise_m(residual);
  f.residual_lag1 = LagOneCorrelation(residual);
  return f;
}

// 40,000 samples of 10 nm white noise plus a 5 Hz sine at 10 kHz whose variance is `excess`
// times the noise's (the RMSE is then sqrt(1 + excess) times the noise).
std::vector<double> NoisePlusSmoothError(double excess, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1e-8);
  std::vector<double> r(40000);
  const double amplitude = std::sqrt(2 * excess) * 1e-8;
  for (size_t i = 0; i < r.size(); ++i)
    r[i] = noise(rng) + amplitude * std::sin(2 * M_PI * 5.0 * double(i) / 1e4);
  return r;
}

TEST(identify_Diagnostics, WhiteNoiseIsWhiteAndASmoothErrorOnTopIsNot) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    EXPECT_TRUE(ResidualIsWhiteNoise({Scored(NoisePlusSmoothError(0.0, seed))})) << seed;
    // 5 % of excess variance (2.5 % of RMSE): within kWhiteRmseOverNoise, so the RMSE alone
    // would pass it, but its lag-1 correlation of about 0.048 is 9 standard errors (0.005).
    const LogFit smooth = Scored(NoisePlusSmoothError(0.05, seed));
    EXPECT_LE(RmseOverNoise({smooth}), kWhiteRmseOverNoise) << seed;
    EXPECT_NEAR(smooth.residual_lag1, 0.05 / 1.05, 0.015) << seed;
    EXPECT_FALSE(ResidualIsWhiteNoise({smooth})) << seed;
    // A white residual whose RMSE is 1.1x the noise estimate (as when the noise estimate is
    // low): the RMSE half of the test says no.
    LogFit loud = Scored(NoisePlusSmoothError(0.0, seed));
    loud.noise_m = loud.rmse_m / 1.1;
    EXPECT_FALSE(ResidualIsWhiteNoise({loud})) << seed;
    // A log scored without fitted_samples counts all its samples.
    LogFit unfitted = Scored(NoisePlusSmoothError(0.0, seed));
    unfitted.fitted_samples = 0;
    EXPECT_TRUE(ResidualIsWhiteNoise({unfitted})) << seed;
    // A log that is white next to one that is not: not white.
    EXPECT_FALSE(ResidualIsWhiteNoise({Scored(NoisePlusSmoothError(0.0, seed)), smooth})) << seed;
  }
}

}  // namespace
}  // namespace pzt::identify

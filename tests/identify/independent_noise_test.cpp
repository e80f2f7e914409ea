// Noise levels independent of the residual (independent_noise.hpp) and spectral lines
// (spectral_lines.hpp) against generated truth: the input's period, the period-to-period noise
// of a log whose model is wrong, the user's sensor noise held against the residual, and lines
// of known frequency and amplitude in noise (and none in noise alone).

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "pzt/identify/identify.hpp"
#include "pzt/identify/independent_noise.hpp"
#include "pzt/identify/spectral_lines.hpp"
#include "pzt/identify/testing/generate.hpp"

namespace pzt::identify {
namespace {

// A 5 Hz triangle from rest, 1 s at 10 kHz (5 periods), 10 nm white noise.
GenerateOptions Triangle() {
  GenerateOptions g;
  g.excitation = Excitation::kTriangle;
  g.duration_s = 1.0;
  g.noise_m = 1e-8;
  return g;
}

TEST(identify_IndependentNoise, FindsTheInputPeriod) {
  EXPECT_EQ(InputPeriod_samples(GenerateLog(StageParams{}, Triangle())), 2000u);
  GenerateOptions random = Triangle();
  random.excitation = Excitation::kRandomTriangles;
  EXPECT_EQ(InputPeriod_samples(GenerateLog(StageParams{}, random)), 0u);
}

// The truth's hysteresis exponent is 2, the fit's 1 (fixed by default): a model error the
// residual's noise model takes for noise. The differences between periods do not see it: the
// period-to-period noise is the true 10 nm within 5 %, and the residual's is above it.
TEST(identify_IndependentNoise, PeriodToPeriodNoiseIgnoresModelError) {
  StageParams truth;
  truth.n = 2.0;
  const StageLog log = GenerateLog(truth, Triangle());
  const IdentifyResult fit = Identify({log}, ParameterSpec(), IdentifyOptions());
  const IndependentNoise& noise = fit.logs[0].independent_noise;
  ASSERT_EQ(noise.source, "period-to-period") << noise.Describe();
  EXPECT_EQ(noise.period_samples, 2000u);
  EXPECT_NEAR(noise.rms_m, 1e-8, 0.05e-8) << noise.Describe();
  EXPECT_GT(noise.residual_rms_m, noise.rms_m) << noise.Describe();
}

// The user's sensor noise: the truth's 10 nm agrees with the residual (no warning, the
// intervals reported); 5 nm says the residual holds more than the noise (the intervals
// withheld, a warning); 30 nm says the number does not describe the log (a warning only).
TEST(identify_IndependentNoise, TheGivenSensorNoiseIsHeldAgainstTheResidual) {
  GenerateOptions g = Triangle();
  g.excitation = Excitation::kRandomTriangles;  // not periodic: the user's level alone
  const StageLog log = GenerateLog(StageParams{}, g);
  IdentifyOptions options;
  options.sensor_noise_m = 1e-8;
  const IdentifyResult right = Identify({log}, ParameterSpec(), options);
  const IndependentNoise& noise = right.logs[0].independent_noise;
  EXPECT_EQ(noise.source, "user");
  EXPECT_NEAR(noise.ratio, 1.0, 0.05) << noise.Describe();
  EXPECT_FALSE(noise.excess());
  EXPECT_TRUE(right.uncertainty.Reported());
  EXPECT_TRUE(right.diagnostics.warnings.empty());

  options.sensor_noise_m = 5e-9;
  const IdentifyResult low = Identify({log}, ParameterSpec(), options);
  EXPECT_TRUE(low.logs[0].independent_noise.excess());
  EXPECT_FALSE(low.uncertainty.Reported());
  ASSERT_FALSE(low.diagnostics.warnings.empty());
  EXPECT_NE(low.diagnostics.warnings.back().find("model error"), std::string::npos);

  options.sensor_noise_m = 3e-8;
  const IdentifyResult high = Identify({log}, ParameterSpec(), options);
  EXPECT_TRUE(high.logs[0].independent_noise.below());
  EXPECT_TRUE(high.uncertainty.Reported());
  ASSERT_EQ(high.diagnostics.warnings.size(), 1u);
  EXPECT_NE(high.diagnostics.warnings[0].find("does not describe"), std::string::npos);
}

// Over a bandwidth: 10 nm of white noise over 0-5 kHz is 10 nm / sqrt(5) over 0-1 kHz.
TEST(identify_IndependentNoise, TheBandwidthSelectsTheBand) {
  NoiseModel white;
  white.source = "residual";
  white.rms = white.innovation_rms = 1e-8;
  white.rate_Hz = 1e4;
  EXPECT_NEAR(BandRms(white, 0, 1000), 1e-8 / std::sqrt(5.0), 1e-12);
  IndependentNoise user = UserNoise(1e-8 / std::sqrt(5.0), 1000, 1e4);
  CompareWithResidual(white, 10000, &user);
  EXPECT_NEAR(user.ratio, 1.0, 1e-3);
}

// A 37.3 Hz line of 5 nm and a 60 Hz one of 3 nm in 10 nm white noise: both found, their
// frequencies within 0.05 Hz and amplitudes within 10 %; noise alone has no line in 20 draws.
TEST(identify_SpectralLines, FindsLinesOfKnownAmplitudeAndNoneInNoise) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0.0, 1e-8);
  const double rate = 1e4;
  std::vector<double> x(10001);
  for (size_t i = 0; i < x.size(); ++i)
    x[i] = normal(rng) + 5e-9 * std::sin(2 * M_PI * 37.3 * i / rate + 0.4) +
           3e-9 * std::cos(2 * M_PI * 60.0 * i / rate);
  const std::vector<SpectralLine> lines = FindSpectralLines(x, rate);
  ASSERT_EQ(lines.size(), 2u) << DescribeLines(lines);
  EXPECT_NEAR(lines[0].frequency_Hz, 37.3, 0.05);
  EXPECT_NEAR(lines[0].amplitude_m, 5e-9, 0.5e-9);
  EXPECT_FALSE(lines[0].mains);
  EXPECT_NEAR(lines[1].frequency_Hz, 60.0, 0.05);
  EXPECT_NEAR(lines[1].amplitude_m, 3e-9, 0.3e-9);
  EXPECT_TRUE(lines[1].mains);
  int false_lines = 0;
  for (int draw = 0; draw < 20; ++draw) {
    for (double& v : x) v = normal(rng);
    false_lines += int(FindSpectralLines(x, rate).size());
  }
  EXPECT_EQ(false_lines, 0);
}

}  // namespace
}  // namespace pzt::identify

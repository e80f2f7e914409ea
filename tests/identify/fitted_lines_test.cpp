// Spectral lines fitted as nuisance sinusoids (fitted_lines.hpp, --fit-lines): the sinusoids'
// least squares against the generator's amplitudes and the analytic standard error under white
// noise, and the impairment suite's hum (20 nm at 50 Hz, 7 nm at 150 Hz, known truth) fitted
// with the lines: the parameters' intervals and the amplitudes' contain the truth.

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "pzt/identify/fitted_lines.hpp"
#include "pzt/identify/identify.hpp"
#include "pzt/identify/testing/impairments.hpp"

namespace pzt::identify {
namespace {

// Under white noise sigma over N samples, each of a line's two coefficients has variance
// 2 sigma^2 / N, and so has its amplitude.
TEST(identify_FittedLines, AmplitudesAndTheirErrorsUnderWhiteNoise) {
  const int n = 10000;
  const double sigma = 10.0;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, sigma);
  std::vector<double> t(n), x(n);
  for (int i = 0; i < n; ++i) {
    t[i] = 0.25 + i / 1e4;
    x[i] = 3.0 + 20 * std::cos(2 * M_PI * 50 * t[i] + 0.4) + 7 * std::sin(2 * M_PI * 150 * t[i]) +
           normal(rng);
  }
  const std::vector<FittedLine> lines = FitLines(x, t, {50.0, 150.0}, NoiseModel());
  ASSERT_EQ(lines.size(), 2u);
  const double se = sigma * std::sqrt(2.0 / n);
  for (const FittedLine& l : lines) EXPECT_NEAR(l.amplitude_std_error_m, se, 0.05 * se);
  EXPECT_NEAR(lines[0].amplitude_m, 20.0, 4 * se);
  EXPECT_NEAR(lines[1].amplitude_m, 7.0, 4 * se);
  // The phase at the first sample: 50 Hz at t = 0.25 s is 12.5 periods on, 0.4 + pi.
  EXPECT_NEAR(std::remainder(lines[0].phase_rad - (0.4 + M_PI), 2 * M_PI), 0.0, 0.05);
  // The log less the lines is the noise and the constant.
  double rms = 0;
  for (int i = 0; i < n; ++i) rms += std::pow(x[i] - 3.0 - LinesAt(lines, t[i], t[0]), 2) / n;
  EXPECT_NEAR(std::sqrt(rms), sigma, 0.03 * sigma);
}

// Hum with --fit-lines: the lines found at 50 and 150 Hz with intervals containing the
// generator's 20 and 7 nm, and every parameter right (within 0.5 % or its simultaneous
// interval), intervals reported, no warning.
TEST(identify_FittedLines, HumFittedAsLinesIsRight) {
  IdentifyOptions with_lines;
  with_lines.fit_lines = true;
  for (const int draw : {0, 1}) {
    const ImpairmentCase c = MakeImpairmentCase("hum", draw, 1, with_lines);
    const IdentifyResult fit = Identify({MakeImpairedLog(c)}, c.spec, c.options);
    const std::vector<FittedLine>& lines = fit.logs[0].fitted_lines;
    ASSERT_GE(lines.size(), 2u) << draw;
    for (const auto& [f, amplitude] : {std::pair{50.0, 20e-9}, std::pair{150.0, 7e-9}}) {
      bool found = false;
      for (const FittedLine& l : lines)
        if (std::abs(l.frequency_Hz - f) < 0.5) {
          found = true;
          EXPECT_LE(l.amplitude_ci_low_m, amplitude) << draw << " " << f;
          EXPECT_GE(l.amplitude_ci_high_m, amplitude) << draw << " " << f;
        }
      EXPECT_TRUE(found) << draw << " " << f;
    }
    const ImpairmentResult r = JudgeImpairment(c, fit, CleanTolerance(c));
    EXPECT_EQ(r.verdict, ImpairmentVerdict::kRight)
        << draw << ": " << r.worst << " " << r.worst_half_widths << " " << r.first_warning;
    EXPECT_TRUE(fit.uncertainty.Reported()) << draw;
  }
}

}  // namespace
}  // namespace pzt::identify

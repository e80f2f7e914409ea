// The Bouc-Wen oscillator against independent truth: a fine Runge-Kutta solution of its
// time-domain equations (no exact update, no reversal handling), the benchmark's own test sets
// predicted from the benchmark's true parameters, and finite differences for the Jets.

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "pzt/core/periodic.hpp"
#include "pzt/io/table.hpp"
#include "pzt/models/band_limited_input.hpp"
#include "pzt/models/bouc_wen_oscillator.hpp"
#include "pzt/models/decimation_filter.hpp"

namespace pzt {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRate_Hz = 750.0;

// Three sines (7, 23, 61 Hz; 40 N each) faded in over 0.2 s, so the input is smooth from t = 0.
double TestForce_N(double t) {
  const double fade = t < 0 ? 0.0 : (t < 0.2 ? std::pow(std::sin(0.5 * kPi * t / 0.2), 2) : 1.0);
  return fade * 40.0 *
         (std::sin(2 * kPi * 7 * t) + std::sin(2 * kPi * 23 * t + 1.0) +
          std::sin(2 * kPi * 61 * t + 2.0));
}

// y at the samples of the time-domain equations, RK4 at step h with the force evaluated exactly.
std::vector<double> ReferenceResponse(const OscillatorParams& p, size_t samples, int substeps) {
  auto f = [&](double t, const std::array<double, 3>& s) {
    const double y = s[0], v = s[1], z = s[2];
    return std::array<double, 3>{v,
                                 (TestForce_N(t) - p.c_Ns_per_m * v - p.k_N_per_m * y - z) / p.m_kg,
                                 p.alpha_N_per_m * v - p.beta_gamma_per_m * std::abs(v) * z -
                                     p.beta_delta_per_m * v * std::abs(z)};
  };
  std::vector<double> out(samples);
  std::array<double, 3> s{0, 0, 0}, tmp;
  const double h = 1.0 / kRate_Hz / substeps;
  for (size_t i = 0; i < samples; ++i) {
    out[i] = s[0];
    for (int j = 0; j < substeps; ++j) {
      const double t = (double(i) + double(j) / substeps) / kRate_Hz;
      const auto k1 = f(t, s);
      for (int q = 0; q < 3; ++q) tmp[q] = s[q] + 0.5 * h * k1[q];
      const auto k2 = f(t + 0.5 * h, tmp);
      for (int q = 0; q < 3; ++q) tmp[q] = s[q] + 0.5 * h * k2[q];
      const auto k3 = f(t + 0.5 * h, tmp);
      for (int q = 0; q < 3; ++q) tmp[q] = s[q] + h * k3[q];
      const auto k4 = f(t + h, tmp);
      for (int q = 0; q < 3; ++q) s[q] += h / 6 * (k1[q] + 2 * k2[q] + 2 * k3[q] + k4[q]);
    }
  }
  return out;
}

double Rms(const std::vector<double>& a, const std::vector<double>& b, size_t from = 0) {
  double sum = 0.0;
  for (size_t i = from; i < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(sum / double(a.size() - from));
}

std::vector<double> Simulate(const OscillatorParams& p, const BandLimitedInput& input,
                             size_t samples, const OscillatorSimulationOptions& options = {}) {
  std::vector<double> y(samples);
  const IntegrationStats stats = SimulateOscillator(
      p, input, samples, options, {}, [&](size_t i, double yi, double, double) { y[i] = yi; });
  EXPECT_EQ(stats.status, IntegrationStatus::kSuccess);
  return y;
}

TEST(models_BandLimitedInputTest, RecoversASineAtAFifthOfTheRateBetweenSamples) {
  std::vector<double> u(2000);
  const double f = 0.2 * kRate_Hz;
  for (size_t i = 0; i < u.size(); ++i) u[i] = std::sin(2 * kPi * f * i / kRate_Hz + 0.3);
  const BandLimitedInput input(0.0, 1 / kRate_Hz, u);
  double max_error = 0.0;
  for (double t = 100 / kRate_Hz; t < 1900 / kRate_Hz; t += 0.37e-4)
    max_error = std::max(max_error, std::abs(input.Value(t) - std::sin(2 * kPi * f * t + 0.3)));
  EXPECT_LT(max_error, 1e-5);  // linear interpolation: 0.19
}

TEST(models_BandLimitedInputTest, PeriodicExtensionRepeatsTheLog) {
  std::vector<double> u(64);
  for (size_t i = 0; i < u.size(); ++i) u[i] = std::cos(2 * kPi * 3 * i / 64.0);
  const BandLimitedInput input(1.0, 0.5, u, BandLimitedInput::Extension::kPeriodic);
  for (double t : {1.1, 7.3, 30.2}) EXPECT_NEAR(input.Value(t + 32.0 * 3), input.Value(t), 1e-12);
  EXPECT_NEAR(input.Value(1.0 + 0.25), std::cos(2 * kPi * 3 * 0.5 / 64.0), 1e-6);
}

TEST(models_BoucWenOscillatorTest, MatchesAFineTimeDomainSolution) {
  const OscillatorParams truth;  // the benchmark's parameters: strongly hysteretic at 40 N
  const size_t samples = 1500;   // 2 s
  std::vector<double> u(samples);
  for (size_t i = 0; i < samples; ++i) u[i] = TestForce_N(i / kRate_Hz);
  const BandLimitedInput input(0.0, 1 / kRate_Hz, u);
  const std::vector<double> reference = ReferenceResponse(truth, samples, 400);
  const std::vector<double> y = Simulate(truth, input, samples);
  double rms_y = 0.0;
  for (double v : reference) rms_y += v * v / samples;
  ASSERT_GT(std::sqrt(rms_y), 3e-4);
  EXPECT_LT(Rms(y, reference), 2e-9);  // ~4e-6 of the RMS: the input reconstruction
  // Without the hysteretic force (z = alpha y) the response differs by ~40 % of its RMS.
  OscillatorParams linear = truth;
  linear.beta_gamma_per_m = linear.beta_delta_per_m = 0.0;
  EXPECT_GT(Rms(Simulate(linear, input, samples), reference), 1e-4);
}

TEST(models_BoucWenOscillatorTest, FixedStepsEndingAtReversalsConvergeAtFourthOrder) {
  const size_t samples = 1500;
  std::vector<double> u(samples);
  for (size_t i = 0; i < samples; ++i) u[i] = TestForce_N(i / kRate_Hz);
  const BandLimitedInput input(0.0, 1 / kRate_Hz, u);
  const OscillatorParams truth;
  OscillatorSimulationOptions fine;
  fine.integrator.relative_tolerance = fine.integrator.absolute_tolerance = 1e-12;
  const std::vector<double> reference = Simulate(truth, input, samples, fine);
  auto error = [&](int substeps) {
    OscillatorSimulationOptions fixed;
    fixed.fixed_substeps = substeps;
    return Rms(Simulate(truth, input, samples, fixed), reference);
  };
  const double e2 = error(2), e4 = error(4);
  // Halving the step divides the error by 2^4 = 16 (steps across the kinks of z would give 4).
  EXPECT_GT(e2 / e4, 10.0) << e2 << " " << e4;
  EXPECT_LT(e4, 5e-9);
}

TEST(models_BoucWenOscillatorTest, JetDerivativesMatchCentralDifferences) {
  using Jet = ceres::Jet<double, 6>;
  std::vector<double> u(300);
  for (size_t i = 0; i < u.size(); ++i) u[i] = TestForce_N(i / kRate_Hz + 0.2);
  const BandLimitedInput input(0.0, 1 / kRate_Hz, u);
  const OscillatorParams p;
  OscillatorParameters<Jet> pj = p.Cast<Jet>();
  Jet* fields[6] = {&pj.m_kg,          &pj.c_Ns_per_m,       &pj.k_N_per_m,
                    &pj.alpha_N_per_m, &pj.beta_gamma_per_m, &pj.beta_delta_per_m};
  for (int j = 0; j < 6; ++j) fields[j]->v[j] = 1.0;
  OscillatorSimulationOptions options;
  options.integrator.relative_tolerance = options.integrator.absolute_tolerance = 1e-11;
  Jet y_end;
  SimulateOscillator(pj, input, u.size(), options, {},
                     [&](size_t i, const Jet& y, const Jet&, const Jet&) {
                       if (i + 1 == u.size()) y_end = y;
                     });
  const auto& names = OscillatorParameterNames();
  for (int j = 0; j < 6; ++j) {
    const double value = GetOscillatorParameter(p, names[j]);
    const double step = 1e-3 * std::abs(value);  // far above the run-to-run noise
    OscillatorParams plus = p, minus = p;
    SetOscillatorParameter(plus, names[j], value + step);
    SetOscillatorParameter(minus, names[j], value - step);
    const double derivative = (Simulate(plus, input, u.size(), options).back() -
                               Simulate(minus, input, u.size(), options).back()) /
                              (2 * step);
    EXPECT_NEAR(y_end.v[j], derivative, 2e-4 * std::abs(derivative) + 1e-14) << names[j];
  }
  // The Jet run also controls the error of the derivatives, so its steps differ slightly.
  EXPECT_NEAR(y_end.a, Simulate(p, input, u.size(), options).back(), 1e-12);
}

TEST(models_DecimationFilterTest, EquivalentMatchesTheChainBelowFourTenthsOfTheRate) {
  const ZeroPhaseFir fir = OutputFilterByName("benchmark-decimation");
  EXPECT_NEAR(fir.Response(0.0), 1.0, 1e-12);
  for (double f_Hz : {35.0, 150.0, 250.0, 300.0})
    EXPECT_NEAR(fir.Response(f_Hz / kRate_Hz),
                DecimationChainResponse({2, 2, 5}, 30, kRate_Hz, f_Hz), 2e-5)
        << f_Hz;
  // The chain's own numbers: unit gain at DC, -6 dB at the last stage's cutoff (375 Hz).
  EXPECT_NEAR(DecimationChainResponse({2, 2, 5}, 30, kRate_Hz, 375.0), 0.5, 0.01);
  EXPECT_THROW(OutputFilterByName("sinc"), InvalidArgument);
}

struct BenchmarkLog {
  std::vector<double> u, y;
};

BenchmarkLog ReadBenchmark(const std::string& name) {
  const Table table = ReadTable(std::string(PZT_SOURCE_DIR) + "/datasets/boucwen/" + name);
  return {table.columns[FindColumn(table, "u_N")], table.columns[FindColumn(table, "y_m")]};
}

// Reference figures (the true parameters through an RK4 simulator, with the
// benchmark's decimation filter): multisine ~1.2e-7 m, sine sweep ~2.35e-6 m.
TEST(models_BoucWenBenchmarkTest, TrueParametersPredictTheMultisineTestSet) {
  const BenchmarkLog log = ReadBenchmark("test_multisine.csv");
  const BandLimitedInput input(0.0, 1 / kRate_Hz, log.u, BandLimitedInput::Extension::kPeriodic);
  const OscillatorParams truth;
  const auto periodic = PredictPeriodic<double>(log.u.size(), PeriodicOptions{},
                                                [&](size_t samples, std::vector<double>& out) {
                                                  out = Simulate(truth, input, samples);
                                                  return true;
                                                });
  ASSERT_TRUE(periodic.simulated);
  EXPECT_TRUE(periodic.converged) << periodic.period_change;
  std::vector<double> filtered;
  OutputFilterByName("benchmark-decimation").Apply(periodic.output, true, &filtered);
  EXPECT_LT(Rms(filtered, log.y), 1.4e-7);
  EXPECT_GT(Rms(filtered, log.y), 0.9e-7);         // the integrators differ
  EXPECT_GT(Rms(periodic.output, log.y), 2.2e-7);  // unfiltered
  // From rest (no warm-up) the start-up transient dominates.
  EXPECT_GT(Rms(Simulate(truth, input, log.u.size()), log.y), 1e-5);
}

TEST(models_BoucWenBenchmarkTest, TrueParametersPredictTheSineSweepTestSet) {
  const BenchmarkLog log = ReadBenchmark("test_sinesweep.csv");
  const BandLimitedInput input(0.0, 1 / kRate_Hz, log.u);
  std::vector<double> filtered;
  OutputFilterByName("benchmark-decimation")
      .Apply(Simulate(OscillatorParams{}, input, log.u.size()), false, &filtered);
  EXPECT_NEAR(Rms(filtered, log.y), 2.4e-6, 0.1e-6);
}

}  // namespace
}  // namespace pzt

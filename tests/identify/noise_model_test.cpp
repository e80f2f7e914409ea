// The noise model (noise_model.hpp) and the misfit test (misfit.hpp) against independent
// truth: the equivalent noise bandwidth of a Butterworth filter from its impulse response, the
// Monte Carlo spread of a least-squares slope under AR(1) noise, and residuals of known make-up.

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "pzt/identify/misfit.hpp"
#include "pzt/identify/noise_model.hpp"

namespace pzt::identify {
namespace {

// n samples of unit white noise through a 2nd-order Butterworth low-pass at cutoff (bilinear),
// and the filter's impulse response (first 4000 samples).
struct Filtered {
  std::vector<double> noise, impulse;
};
Filtered Butterworth(size_t n, double rate_Hz, double cutoff_Hz, uint64_t seed) {
  const double k = std::tan(M_PI * cutoff_Hz / rate_Hz),
               norm = 1 / (1 + std::sqrt(2.0) * k + k * k);
  const double b0 = k * k * norm, b1 = 2 * b0, b2 = b0;
  const double a1 = 2 * (k * k - 1) * norm, a2 = (1 - std::sqrt(2.0) * k + k * k) * norm;
  auto run = [&](auto input, size_t count) {
    std::vector<double> out;
    double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
    for (size_t i = 0; i < count; ++i) {
      const double x = input(i), y = b0 * x + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
      x2 = x1, x1 = x, y2 = y1, y1 = y;
      out.push_back(y);
    }
    return out;
  };
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Filtered f;
  f.noise = run([&](size_t) { return normal(rng); }, n + 1000);
  f.noise.erase(f.noise.begin(), f.noise.begin() + 1000);
  f.impulse = run([](size_t i) { return i == 0 ? 1.0 : 0.0; }, 4000);
  return f;
}

TEST(identify_NoiseModel, WhiteNoiseIsWhite) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 2.0);
  std::vector<double> x(20000);
  for (double& v : x) v = normal(rng);
  const NoiseModel m = FitNoiseModel(x, 10000.0);
  EXPECT_EQ(m.source, "residual");
  EXPECT_NEAR(m.rms, 2.0, 0.05);
  EXPECT_NEAR(m.low_frequency_ratio, 1.0, 0.2);
  EXPECT_NEAR(m.bandwidth_Hz(), 5000.0, 1000.0);
}

TEST(identify_NoiseModel, FindsTheBandwidthOfFilteredNoise) {
  for (const double cutoff : {1000.0, 4000.0}) {
    const Filtered f = Butterworth(20000, 10000.0, cutoff, 5);
    // The truth: rms^2 = sum h^2, one-sided density at 0 = 2 H(1)^2 / rate, H(1) = sum h.
    double h2 = 0, h1 = 0;
    for (double h : f.impulse) {
      h2 += h * h;
      h1 += h;
    }
    const double bandwidth = 10000.0 * h2 / (2 * h1 * h1);
    const NoiseModel m = FitNoiseModel(f.noise, 10000.0);
    EXPECT_NEAR(m.rms, std::sqrt(h2), 0.03 * std::sqrt(h2)) << cutoff;
    EXPECT_NEAR(m.bandwidth_Hz(), bandwidth, 0.15 * bandwidth) << cutoff;
    // The third difference's white-noise reading sees only the top of the band.
    EXPECT_GT(m.order(), 1) << cutoff;
  }
}

// The slope of a straight line fitted by least squares to AR(1) noise (rho 0.95): the
// sandwich's standard error against the spread over draws, and the white-noise one's.
TEST(identify_NoiseModel, TheSandwichHoldsUnderCorrelatedNoise) {
  const int n = 2000, draws = 300;
  const double rho = 0.95;
  Eigen::MatrixXd j(n, 2);
  for (int i = 0; i < n; ++i) j.row(i) << 1.0, double(i) / n;
  const Eigen::MatrixXd inverse = (j.transpose() * j).inverse();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> slopes, sandwich_se, white_se;
  for (int d = 0; d < draws; ++d) {
    Eigen::VectorXd e(n);
    double state = normal(rng) / std::sqrt(1 - rho * rho);
    for (int i = 0; i < n; ++i) e(i) = state = rho * state + normal(rng);
    const Eigen::VectorXd theta = inverse * j.transpose() * e;
    const Eigen::VectorXd r = e - j * theta;
    slopes.push_back(theta(1));
    const NoiseModel m = FitNoiseModel(std::vector<double>(r.data(), r.data() + n), 1.0);
    const Eigen::MatrixXd c = inverse * CovarianceSandwich(m, j) * inverse;
    sandwich_se.push_back(std::sqrt(c(1, 1)));
    white_se.push_back(std::sqrt(r.squaredNorm() / (n - 2) * inverse(1, 1)));
  }
  double mean = 0, var = 0, sandwich = 0, white = 0;
  for (double s : slopes) mean += s / draws;
  for (double s : slopes) var += (s - mean) * (s - mean) / (draws - 1);
  for (int d = 0; d < draws; ++d) {
    sandwich += sandwich_se[d] / draws;
    white += white_se[d] / draws;
  }
  EXPECT_NEAR(sandwich, std::sqrt(var), 0.2 * std::sqrt(var));
  EXPECT_LT(white, 0.3 * std::sqrt(var));  // (1 - rho) / (1 + rho) of the information
}

// G_k = sum_t J_t' J_{t+k}, k = 0 .. lags.
std::vector<Eigen::MatrixXd> LaggedGram(const Eigen::MatrixXd& j, int lags) {
  std::vector<Eigen::MatrixXd> g;
  for (int k = 0; k <= lags; ++k)
    g.push_back(j.topRows(j.rows() - k).transpose() * j.bottomRows(j.rows() - k));
  return g;
}

// Under white noise (an AR(0) model) the depletion is the classical degrees of freedom: the
// residual's variance reads (N - p) / N of the noise's.
TEST(identify_NoiseModel, TheDepletionOfWhiteNoiseIsTheDegreesOfFreedom) {
  const int n = 500, p = 3;
  Eigen::MatrixXd j(n, p);
  for (int i = 0; i < n; ++i) j.row(i) << 1.0, std::sin(0.01 * i), double(i) / n;
  NoiseModel white;
  white.source = "residual";
  white.innovation_rms = white.rms = 2.0;
  white.rate_Hz = 1.0;
  const std::vector<Eigen::MatrixXd> g = LaggedGram(j, DepletionLags(0));
  const Eigen::MatrixXd meat = CovarianceSandwich(white, j);
  const Eigen::MatrixXd added = DepletionMeat(white, g, (j.transpose() * j).inverse(), n);
  EXPECT_LE((added - meat * double(p) / (n - p)).norm(), 1e-9 * meat.norm());
}

// Least squares on eight slow columns under 1 kHz-filtered noise: the sandwich with the noise
// model fitted to the residual against the one under the noise's true covariance (from the
// filter's impulse response), averaged over draws. The residual lacks the noise along the
// columns, so the plain sandwich reads low; with the depletion put back it does not.
TEST(identify_NoiseModel, TheDepletionPutBackRestoresTheSandwich) {
  const int n = 4000, p = 8, draws = 60;
  Eigen::MatrixXd j(n, p);
  for (int i = 0; i < n; ++i) {
    const double t = i / 1e4, phase = std::fmod(5 * t, 1.0), s = 2 * t / 0.4 - 1;
    const double tri = phase < 0.5 ? 2 * phase : 2 - 2 * phase;
    j.row(i) << 1.0, s, s * s, tri, tri * tri, std::sin(2 * M_PI * 20 * t),
        std::cos(2 * M_PI * 20 * t), std::sin(2 * M_PI * 45 * t);
  }
  const Eigen::MatrixXd inverse = (j.transpose() * j).inverse();
  const Filtered shape = Butterworth(10, 1e4, 1000.0, 1);
  Eigen::MatrixXd truth = Eigen::MatrixXd::Zero(p, p);
  for (int k = 0; k < 300; ++k) {
    double gamma = 0;
    for (size_t i = 0; i + size_t(k) < shape.impulse.size(); ++i)
      gamma += shape.impulse[i] * shape.impulse[i + size_t(k)];
    const Eigen::MatrixXd g = j.topRows(n - k).transpose() * j.bottomRows(n - k);
    truth += k == 0 ? Eigen::MatrixXd(gamma * g) : Eigen::MatrixXd(gamma * (g + g.transpose()));
  }
  const Eigen::VectorXd true_variance = (inverse * truth * inverse).diagonal();
  double plain = 0, corrected = 0;
  for (int d = 0; d < draws; ++d) {
    const Filtered f = Butterworth(n, 1e4, 1000.0, 100 + uint64_t(d));
    const Eigen::VectorXd e = Eigen::Map<const Eigen::VectorXd>(f.noise.data(), n);
    const Eigen::VectorXd r = e - j * (inverse * (j.transpose() * e));
    const NoiseModel m = FitNoiseModel(std::vector<double>(r.data(), r.data() + n), 1e4);
    const Eigen::MatrixXd meat = CovarianceSandwich(m, j);
    const Eigen::MatrixXd added =
        DepletionMeat(m, LaggedGram(j, DepletionLags(m.order())), inverse, n);
    plain += (inverse * meat * inverse).diagonal().cwiseQuotient(true_variance).mean() / draws;
    corrected +=
        (inverse * (meat + added) * inverse).diagonal().cwiseQuotient(true_variance).mean() / draws;
  }
  std::printf("variance over the truth's: plain %.4f, depletion put back %.4f\n", plain, corrected);
  EXPECT_NEAR(corrected, 1.0, 0.03);
  EXPECT_LT(plain, corrected - 0.03);
}

// A fit's residual for the misfit test: the model y = theta p(t) + c with p a triangle, fitted
// by least squares to y = p + extra + noise (filtered, so coloured).
MisfitInput Residual(const std::vector<double>& extra, uint64_t seed, Eigen::MatrixXd* j,
                     Eigen::VectorXd* r) {
  const size_t n = extra.size();
  const Filtered f = Butterworth(n, 10000.0, 1000.0, seed);
  MisfitInput in;
  in.log = "synthetic";
  j->resize(n, 2);
  Eigen::VectorXd y(n);
  for (size_t i = 0; i < n; ++i) {
    const double t = double(i) / 10000.0, phase = std::fmod(5 * t, 1.0);
    const double p = phase < 0.5 ? 2 * phase : 2 - 2 * phase;
    in.t_s.push_back(t);
    in.u.push_back(80 * p);
    (*j)(i, 0) = p;
    (*j)(i, 1) = 1.0;
    y(i) = p + extra[i] + 0.01 * f.noise[i] / 0.42;
  }
  const Eigen::VectorXd theta = j->colPivHouseholderQr().solve(y);
  *r = y - *j * theta;
  for (size_t i = 0; i < n; ++i) in.prediction.push_back(y(i) - (*r)(i));
  in.jacobian = j;
  in.residual = r;
  in.noise = FitNoiseModel(std::vector<double>(r->data(), r->data() + n), 10000.0);
  in.physical = {true, false};
  return in;
}

TEST(identify_Misfit, QuietOnColouredNoiseAndFiresOnDrift) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    Eigen::MatrixXd j;
    Eigen::VectorXd r;
    const MisfitReport quiet =
        TestMisfit({Residual(std::vector<double>(10000, 0.0), seed, &j, &r)});
    EXPECT_FALSE(quiet.Fired()) << seed << ": " << quiet.Describe();
    // A drift of 0.2 over the log (20 times the noise), correlated with the slow part of p.
    std::vector<double> drift(10000);
    for (size_t i = 0; i < drift.size(); ++i) drift[i] = 0.2 * std::pow(double(i) / 1e4, 2);
    const MisfitReport loud = TestMisfit({Residual(drift, seed, &j, &r)});
    EXPECT_TRUE(loud.Fired()) << seed;
    EXPECT_NE(loud.Describe().find("--free drift"), std::string::npos) << loud.Describe();
  }
}

TEST(identify_Misfit, ChiSquareQuantileMatchesTables) {
  EXPECT_NEAR(ChiSquareQuantile(3, 0.05), 7.815, 0.08);
  EXPECT_NEAR(ChiSquareQuantile(10, 0.001), 29.59, 0.3);
}

}  // namespace
}  // namespace pzt::identify

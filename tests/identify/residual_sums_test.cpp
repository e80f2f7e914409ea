// The residual check's sums (ResidualSums), streamed row by row in chunks, against the same
// quantities from the whole matrices: the sandwich's J' Sigma J (CovarianceSandwich), the noise
// model, and the misfit test's Gram matrix of the whitened columns (Whiten, cosines computed
// directly).

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "pzt/identify/misfit.hpp"
#include "pzt/identify/noise_model.hpp"
#include "pzt/identify/residual_sums.hpp"

namespace pzt::identify {
namespace {

// n samples at 10 kHz: an AR(2) noise as the residual, a triangle input and its prediction,
// and a Jacobian of three smooth columns.
struct Log {
  std::vector<double> t, u, y, r;
  Eigen::MatrixXd j;
};
Log MakeLog(int n, uint64_t seed) {
  Log log;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  log.j.resize(n, 3);
  double e1 = 0, e2 = 0;
  for (int i = 0; i < n; ++i) {
    const double t = i / 1e4, phase = std::fmod(7 * t, 1.0);
    const double p = phase < 0.5 ? 2 * phase : 2 - 2 * phase;
    log.t.push_back(t);
    log.u.push_back(80 * p);
    log.y.push_back(p + 0.1 * p * p);
    const double e = 1.6 * e1 - 0.7 * e2 + normal(rng);
    e2 = e1;
    e1 = e;
    log.r.push_back(e);
    log.j.row(i) << p, 1.0, std::sin(2 * M_PI * 40 * t);
  }
  return log;
}

ResidualSums Streamed(const Log& log) {
  ResidualSums sums("synthetic", log.r, log.t.data(), log.u.data(), log.y.data(), 1e4,
                    {true, false, true}, false);
  for (Eigen::Index i = 0; i < log.j.rows(); ++i) {
    const Eigen::VectorXd row = log.j.row(i).transpose();
    sums.Add(row.data());
  }
  return sums;
}

TEST(identify_ResidualSums, TheStreamedSandwichIsTheWholeJacobians) {
  const Log log = MakeLog(20000, 3);
  ResidualSums sums = Streamed(log);
  const NoiseModel whole = FitNoiseModel(log.r, 1e4);
  EXPECT_EQ(sums.noise().ar, whole.ar);
  EXPECT_EQ(sums.noise().innovation_rms, whole.innovation_rms);
  EXPECT_GE(whole.order(), 2);
  // The streamed filter runs forward, CovarianceSandwich's backward: they differ only at the
  // log's ends, by the noise's correlation time over the log's length.
  const Eigen::MatrixXd streamed = sums.Meat(), dense = CovarianceSandwich(whole, log.j);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(streamed(i, i), dense(i, i), 2e-3 * dense(i, i)) << i;
  EXPECT_LE((streamed - dense).norm(), 2e-3 * dense.norm());
}

TEST(identify_ResidualSums, TheMisfitSumsAreTheWhitenedColumnsGram) {
  const Log log = MakeLog(5000, 5);  // ten chunks, and the whitening's history across them
  ResidualSums sums = Streamed(log);
  const MisfitSums m = sums.Misfit();
  ASSERT_TRUE(m.tested);
  const int order = m.noise.order(), n = 5000, p = 3;
  ASSERT_GT(order, 0);
  EXPECT_EQ(m.rows, double(n - order));
  // The Jacobian, cosines of 4 to 24 half-periods and the residual, whitened whole.
  Eigen::MatrixXd x(n, p + kCosineColumns + 1);
  for (int i = 0; i < n; ++i) {
    x.row(i).head(p) = log.j.row(i);
    for (int k = 4; k <= 24; ++k)
      x(i, p + k - 4) = std::cos(M_PI * k * (log.t[i] - log.t[0]) / (log.t[n - 1] - log.t[0]));
    x(i, p + kCosineColumns) = log.r[size_t(i)];
  }
  const Eigen::MatrixXd w = Whiten(m.noise, x).bottomRows(n - order);
  const Eigen::MatrixXd gram = w.transpose() * w;
  std::vector<int> columns = {0, 1, 2};
  for (int k = 0; k < kCosineColumns; ++k) columns.push_back(p + kFamilyColumns + k);
  columns.push_back(int(m.gram.cols()) - 1);
  const Eigen::MatrixXd streamed = m.gram(columns, columns);
  EXPECT_LE((streamed - gram).norm(), 1e-9 * gram.norm());
  // A noise residual has no structure for the test to find.
  EXPECT_FALSE(TestMisfit(std::vector<MisfitSums>{m}).Fired());
}

}  // namespace
}  // namespace pzt::identify

// The intervals of ComputeUncertainty against closed forms: a residual linear in the solver
// coordinates, r = A (x - c) + e, has the covariance sigma^2 (A^T A)^-1 with sigma^2 =
// |r|^2 / (N - p); the marginal ci95 is theta +- 1.96 sigma_i and the simultaneous one (a
// Bonferroni family of the model's free parameters) theta +- z sigma_i with
// 2 (1 - Phi(z)) = 0.05 / family.

#include <cmath>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "pzt/identify/model.hpp"
#include "pzt/identify/uncertainty.hpp"

namespace pzt::identify {
namespace {

TEST(identify_Uncertainty, BonferroniMultiplierIsTheNormalQuantile) {
  EXPECT_NEAR(BonferroniZ(1), 1.959963984540054, 1e-12);  // Phi^-1(0.975)
  EXPECT_NEAR(NormalQuantile(0.5), 0.0, 1e-14);
  EXPECT_NEAR(NormalQuantile(0.8413447460685429), 1.0, 1e-12);  // Phi(1)
  for (int family : {2, 6, 7, 11}) {
    const double z = BonferroniZ(family);
    EXPECT_NEAR(family * std::erfc(z / std::sqrt(2.0)), 0.05, 1e-12) << family;
  }
  EXPECT_NEAR(BonferroniZ(6), 2.638257, 1e-6);  // tables: z at 1 - 0.05/12
  EXPECT_TRUE(std::isnan(NormalQuantile(1.0)));
}

// r_j = sum_i A_ji (x_i - c_i) + e_j over two free slots of the model block (m: logarithmic,
// gamma: linear) and one nuisance slot; the other model slots do not enter.
class LinearResidual : public ceres::CostFunction {
 public:
  static constexpr int kResiduals = 4;
  LinearResidual() {
    set_num_residuals(kResiduals);
    mutable_parameter_block_sizes()->push_back(8);
    mutable_parameter_block_sizes()->push_back(1);
  }
  static double A(int j, int i) {
    static const double a[kResiduals][3] = {{1, 0.5, 0}, {0.2, 1, 0.3}, {0, 0.4, 1}, {1, 1, 1}};
    return a[j][i];
  }
  static constexpr double kE[kResiduals] = {0.01, -0.02, 0.015, 0.005};
  bool Evaluate(double const* const* x, double* r, double** jacobian) const override {
    const double d[3] = {x[0][0] - kM, x[0][6] - kGamma, x[1][0]};
    for (int j = 0; j < kResiduals; ++j)
      r[j] = A(j, 0) * d[0] + A(j, 1) * d[1] + A(j, 2) * d[2] + kE[j];
    if (jacobian) {
      if (jacobian[0])
        for (int j = 0; j < kResiduals; ++j)
          for (int i = 0; i < 8; ++i)
            jacobian[0][j * 8 + i] = i == 0 ? A(j, 0) : i == 6 ? A(j, 1) : 0;
      if (jacobian[1])
        for (int j = 0; j < kResiduals; ++j) jacobian[1][j] = A(j, 2);
    }
    return true;
  }
  static constexpr double kM = -2.0, kGamma = 0.3;  // solver coordinates: log m, gamma / scale
};

TEST(identify_Uncertainty, MarginalAndSimultaneousIntervalsMatchTheClosedForm) {
  const ModelPtr model = FindModel("piezo-stage");
  std::vector<double> block(8, 0.0), nuisance(1, 0.0);
  block[0] = LinearResidual::kM;
  block[6] = LinearResidual::kGamma;
  ceres::Problem problem;
  problem.AddResidualBlock(new LinearResidual, nullptr, block.data(), nuisance.data());
  problem.SetManifold(block.data(), new ceres::SubsetManifold(8, {1, 2, 3, 4, 5, 7}));
  // The intervals are computed at the point given (here x = c: the residual is e).
  double cost = 0;
  for (double e : LinearResidual::kE) cost += 0.5 * e * e;
  const double m = std::exp(LinearResidual::kM);
  const std::vector<FreeCoordinate> free = {
      {block.data(), 0, "m", m, true, 1.0},
      {block.data(), 6, "gamma", LinearResidual::kGamma, false, 1.0},
      {nuisance.data(), 0, "offset[0]", 0.0, false, 1e-6}};
  const Uncertainty u =
      ComputeUncertainty(problem, free, LinearResidual::kResiduals, cost, *model, block.data());
  ASSERT_TRUE(u.available) << u.message;
  // (A^T A)^-1 by hand (Eigen), sigma^2 = 2 cost / (N - p) = |e|^2 / 1.
  Eigen::Matrix<double, 4, 3> a;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 3; ++i) a(j, i) = LinearResidual::A(j, i);
  const Eigen::Matrix3d covariance = (2 * cost / 1.0) * (a.transpose() * a).inverse();
  const double s_m = std::sqrt(covariance(0, 0)), s_gamma = std::sqrt(covariance(1, 1)),
               s_offset = std::sqrt(covariance(2, 2));
  EXPECT_EQ(u.simultaneous_family, 2);  // m and gamma; the offset is a nuisance parameter
  const double z = 2.241402727604947;   // Phi^-1(1 - 0.05 / 4)
  EXPECT_NEAR(u.simultaneous_z, z, 1e-9);
  EXPECT_NEAR(u.std_error[0], m * s_m, 1e-12 * m);
  EXPECT_NEAR(u.ci_low[0], m * std::exp(-1.96 * s_m), 1e-9 * m);
  EXPECT_NEAR(u.simultaneous_low[0], m * std::exp(-z * s_m), 1e-9 * m);
  EXPECT_NEAR(u.simultaneous_high[0], m * std::exp(z * s_m), 1e-9 * m);
  EXPECT_NEAR(u.ci_high[1], LinearResidual::kGamma + 1.96 * s_gamma, 1e-9);
  EXPECT_NEAR(u.simultaneous_low[1], LinearResidual::kGamma - z * s_gamma, 1e-9);
  EXPECT_NEAR(u.simultaneous_high[1], LinearResidual::kGamma + z * s_gamma, 1e-9);
  EXPECT_NEAR(u.std_error[2], 1e-6 * s_offset, 1e-15);
  EXPECT_TRUE(std::isnan(u.simultaneous_low[2]));
  EXPECT_TRUE(std::isnan(u.simultaneous_high[2]));
}

}  // namespace
}  // namespace pzt::identify

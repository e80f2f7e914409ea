// The deployed loop's margins (sampled_margins.hpp) against independent truth: the eigenvalues
// of the sampled closed loop built from the same zero-order-hold plant by hand. The gain margin
// is where they leave the unit circle; the winding-number stability is theirs.

#include "pzt/tune/sampled_margins.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <Eigen/Eigenvalues>

#include <gtest/gtest.h>

namespace pzt::tune {
namespace {

constexpr double kTs = 1e-4;

StageParams Stage() { return StageParams{}; }  // the thesis stage

// [x, v] over one held sample, and the input column, by the augmented exponential.
void Zoh(const StageParams& p, Eigen::Matrix2d* phi, Eigen::Vector2d* gamma) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  a(0, 1) = 1;
  a(1, 0) = -p.k_N_per_m / p.m_kg;
  a(1, 1) = -p.b_Ns_per_m / p.m_kg;
  a(1, 2) = p.k_N_per_m / p.m_kg * p.d_m_per_V;
  const Eigen::Matrix3d e = (a * kTs).exp();
  *phi = e.topLeftCorner<2, 2>();
  *gamma = e.topRightCorner<2, 1>();
}

// Spectral radius of the sampled loop u_k = -kp/d y_k - ki Ts/d sum_{j<=k} y_j.
double SpectralRadius(double kp, double ki) {
  const StageParams p = Stage();
  Eigen::Matrix2d phi;
  Eigen::Vector2d gamma;
  Zoh(p, &phi, &gamma);
  // State [x, v, s] with s_k = sum_{j<k} y_j; u_k = -(kp + ki Ts)/d x_k - ki Ts/d s_k.
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  const double gx = -(kp + ki * kTs) / p.d_m_per_V, gs = -ki * kTs / p.d_m_per_V;
  m.topLeftCorner<2, 2>() = phi;
  m.block<2, 1>(0, 0) += gamma * gx;
  m.block<2, 1>(0, 2) = gamma * gs;
  m(2, 0) = 1, m(2, 2) = 1;
  // Without an integral the sum is a decoupled state at 1: the loop is [x, v] alone.
  if (ki == 0) return Eigen::Matrix2d(m.topLeftCorner<2, 2>()).eigenvalues().cwiseAbs().maxCoeff();
  return m.eigenvalues().cwiseAbs().maxCoeff();
}

LawMaker PiLaw(double kp, double ki) {
  const double d = Stage().d_m_per_V;
  return [=] {
    auto sum = std::make_shared<double>(0.0);
    return SampledController([=](double, double u_ref, double y) {
      const double e = u_ref - y / d;
      *sum += e;
      return kp * e + ki * kTs * *sum;
    });
  };
}

LoopMargins Margins(double kp, double ki) {
  const SampledLoopResponse r = LineariseSampledLoop(Stage(), 0.0, PiLaw(kp, ki), 10.0,
                                                     10.0 * Stage().d_m_per_V, kTs, 1.0, 0.01, 0.5);
  return ComputeSampledMargins(r);
}

TEST(tune_SampledMargins, ThePlantsDcGainIsTheStages) {
  const SampledLoopResponse r =
      LineariseSampledLoop(Stage(), 0.0, PiLaw(1.0, 0.0), 10.0, 10.0 * Stage().d_m_per_V, kTs, 1.0);
  EXPECT_NEAR(std::abs(r.Plant(1e-3)), Stage().d_m_per_V, 1e-6 * Stage().d_m_per_V);
  // A proportional law's impulse response is -kp / d at n = 0 and nothing after.
  EXPECT_NEAR(r.impulse_V_per_m[0], -1.0 / Stage().d_m_per_V, 1e-3 / Stage().d_m_per_V);
  EXPECT_EQ(r.integral_V_per_m, 0.0);
}

TEST(tune_SampledMargins, TheGainMarginIsWhereTheSampledLoopGoesUnstable) {
  for (const auto& [kp, ki] : {std::pair{1.0, 0.0}, {0.5, 400.0}, {2.0, 2000.0}}) {
    const LoopMargins m = Margins(kp, ki);
    ASSERT_TRUE(std::isfinite(m.gain_margin)) << kp << " " << ki;
    EXPECT_TRUE(m.closed_loop_stable);
    EXPECT_LT(SpectralRadius(kp, ki), 1.0);
    const double g = m.gain_margin;
    EXPECT_LT(SpectralRadius(0.99 * g * kp, 0.99 * g * ki), 1.0) << g;
    EXPECT_GT(SpectralRadius(1.01 * g * kp, 1.01 * g * ki), 1.0) << g;
    // And the winding number says so beyond it.
    EXPECT_FALSE(Margins(1.05 * g * kp, 1.05 * g * ki).closed_loop_stable) << g;
    EXPECT_GT(m.phase_margin_deg, 0.0);
    EXPECT_GE(m.sensitivity_peak, 1.0);
  }
}

}  // namespace
}  // namespace pzt::tune

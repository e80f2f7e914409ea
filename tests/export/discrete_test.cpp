// The discretised controller against independent truth: exact integrals of polynomials, the
// area of a filtered derivative's impulse, a fine integration of the observer over one sample,
// and convergence to the continuous loop as Ts shrinks.

#include "pzt/export/discrete.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/core/observer.hpp"
#include "pzt/export/verify.hpp"

namespace pzt {
namespace {

DiscretizationOptions Methods(DiscreteMethod integral, DiscreteMethod derivative, double ts = 1e-3,
                              double tf = 2e-3) {
  DiscretizationOptions o;
  o.sample_time_s = ts;
  o.integral_method = integral;
  o.derivative_method = derivative;
  o.derivative_filter_s = tf;
  return o;
}

// Integral term alone for e_k = k Ts (a ramp): Ki t^2 / 2 exactly for Tustin, below for
// forward Euler, above for backward Euler.
double IntegralOfRamp(DiscreteMethod m, int steps) {
  const double ts = 1e-3;
  const DiscretePid p =
      DiscretizePid({0.0, 2.0, 0.0}, Methods(m, DiscreteMethod::kBackwardEuler, ts));
  double integral = 0, e_prev = 0;
  for (int k = 1; k <= steps; ++k) {
    const double e = k * ts;
    integral += p.i_c0 * e + p.i_c1 * e_prev;
    e_prev = e;
  }
  return integral;
}

TEST(export_DiscretePid, IntegralMethodsOnARamp) {
  const int n = 100;
  const double exact = 2.0 * std::pow(n * 1e-3, 2) / 2;
  EXPECT_NEAR(IntegralOfRamp(DiscreteMethod::kTrapezoidal, n), exact, 1e-15);
  EXPECT_NEAR(IntegralOfRamp(DiscreteMethod::kForwardEuler, n), 2.0 * 1e-6 * n * (n - 1) / 2,
              1e-15);
  EXPECT_NEAR(IntegralOfRamp(DiscreteMethod::kBackwardEuler, n), 2.0 * 1e-6 * n * (n + 1) / 2,
              1e-15);
}

TEST(export_DiscretePid, FilteredDerivativeOfAUnitStepHasAreaKd) {
  // The impulse response of Kd s / (Tf s + 1) to a unit step of e has area Kd, for every method.
  for (DiscreteMethod m : {DiscreteMethod::kForwardEuler, DiscreteMethod::kBackwardEuler,
                           DiscreteMethod::kTrapezoidal}) {
    const double ts = 1e-3, kd = 0.5;
    const DiscretePid p =
        DiscretizePid({0.0, 0.0, kd}, Methods(DiscreteMethod::kTrapezoidal, m, ts));
    double d = 0, area = 0, e_prev = 0;
    for (int k = 1; k < 20000; ++k) {
      const double e = 1.0;
      d = p.d_a1 * d + p.d_b0 * e + p.d_b1 * e_prev;
      area += d * ts;
      e_prev = e;
    }
    EXPECT_NEAR(area, kd, 1e-9) << DiscreteMethodName(m);
    EXPECT_LT(std::abs(p.d_a1), 1.0) << DiscreteMethodName(m);
  }
}

TEST(export_DiscretePid, RejectsUnstableOrMissingFilters) {
  DiscretizationOptions o =
      Methods(DiscreteMethod::kTrapezoidal, DiscreteMethod::kForwardEuler, 1e-3, 1e-4);
  EXPECT_THROW(o.Validate(), InvalidArgument);  // forward Euler needs Tf >= Ts / 2
  o.derivative_filter_s = -1;
  EXPECT_THROW(o.Validate(), InvalidArgument);
  o = DiscretizationOptions{};
  o.sample_time_s = 0;
  EXPECT_THROW(o.Validate(), InvalidArgument);
  EXPECT_THROW(ParseDiscreteMethod("euler"), InvalidArgument);
  EXPECT_EQ(ParseDiscreteMethod("tustin"), DiscreteMethod::kTrapezoidal);
}

TEST(export_DiscreteObserver, ZeroOrderHoldMatchesAFineIntegration) {
  const StageParams p;
  const Eigen::Vector3d L = DesignObserver(p, {-10, -11, -12}).L;
  const double ts = 1e-4, u = 35.0, y = 2e-5;
  const DiscreteObserver o = DiscretizeObserver(p, L, ts);
  Eigen::Matrix3d m = StageStateMatrix(p);
  m.col(0) -= L;
  const Eigen::Vector3d b(0, p.k_N_per_m * p.d_m_per_V / p.m_kg, 0);
  Eigen::Vector3d z(1e-6, -3e-3, 4e-7);
  const Eigen::Vector3d z_discrete = o.phi * z + o.gamma_u * u + o.gamma_y * y;
  auto f = [&](const Eigen::Vector3d& s) -> Eigen::Vector3d { return m * s + b * u + L * y; };
  const int n = 100000;
  const double h = ts / n;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d k1 = f(z), k2 = f(z + 0.5 * h * k1), k3 = f(z + 0.5 * h * k2),
                          k4 = f(z + h * k3);
    z += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(z_discrete[i], z[i], 1e-10 * (std::abs(z[i]) + 1e-9)) << i;
}

VerifyResult Verify(const PidGains& g, double ts, double allowed = 0.10,
                    const ControllerOptions& controller = {}) {
  DiscretizationOptions o;
  o.sample_time_s = ts;
  VerifyOptions v;
  v.allowed_degradation = allowed;
  v.t_end_s = 0.2;
  v.initial_state = SampledStart::kFirstCommand;  // like for like: only the sampling differs
  return VerifyDiscreteDesign(DesignDiscreteController(controller, g, StageParams{}, o),
                              StageParams{}, v);
}

TEST(export_DiscreteController, ConvergesToTheContinuousLoopAsTsShrinks) {
  const PidGains g{62.61, 80.0102, 0.0};
  double previous = 1e9;
  for (double ts : {1e-4, 1e-5, 1e-6}) {
    const VerifyResult r = Verify(g, ts, 1e9);
    ASSERT_TRUE(r.stable);
    const double rel = std::abs(r.discrete[IndexKind::kIAE] - r.continuous[IndexKind::kIAE]) /
                       r.continuous[IndexKind::kIAE];
    EXPECT_LT(rel, previous / 5) << ts;  // first order in Ts: ~x10 per decade
    previous = rel;
  }
  EXPECT_LT(previous, 0.005);
}

TEST(export_DiscreteController, BackCalculationConvergesToTheContinuousLoopAsTsShrinks) {
  // Driven into the limits, the discrete back-calculation tends to the continuous one; the
  // conditional integration it once fell back to stays a different loop at any Ts.
  ControllerOptions c;
  c.u_min_V = -30;
  c.u_max_V = 100;
  c.anti_windup = AntiWindup::kBackCalculation;
  const PidGains g{62.61, 80.0102, 0.0};
  double previous = 1e9;
  for (double ts : {1e-4, 1e-5, 1e-6}) {
    const VerifyResult r = Verify(g, ts, 1e9, c);
    ASSERT_TRUE(r.stable);
    const double rel = std::abs(r.discrete[IndexKind::kIAE] - r.continuous[IndexKind::kIAE]) /
                       r.continuous[IndexKind::kIAE];
    EXPECT_LT(rel, previous / 5) << ts;
    previous = rel;
  }
  EXPECT_LT(previous, 0.005);
  ControllerOptions clamping = c;
  clamping.anti_windup = AntiWindup::kClamping;
  const VerifyResult substituted = Verify(g, 1e-6, 1e9, clamping);
  const VerifyResult continuous_back = Verify(g, 1e-6, 1e9, c);
  EXPECT_GT(
      std::abs(substituted.discrete[IndexKind::kIAE] - continuous_back.continuous[IndexKind::kIAE]),
      10 * previous * continuous_back.continuous[IndexKind::kIAE]);
  EXPECT_TRUE(continuous_back.not_carried.empty());
}

TEST(export_DiscreteController, VerifyWarnsAndSuggestsASampleTime) {
  // The thesis gains lean on an ideal derivative: at 10 kHz the discrete loop loses > 10 %.
  const VerifyResult r = Verify({62.61, 80.0102, 0.0301}, 1e-4);
  EXPECT_TRUE(r.stable);
  EXPECT_GT(r.degradation, 0.10);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_GT(r.suggested_sample_time_s, 0.0);
  EXPECT_LT(r.suggested_sample_time_s, 1e-4);
  // And the suggestion holds.
  const VerifyResult s = Verify({62.61, 80.0102, 0.0301}, r.suggested_sample_time_s);
  EXPECT_LE(s.degradation, 0.10);
  EXPECT_TRUE(s.warnings.empty());
}

TEST(export_DiscreteController, VerifyFlagsAnUnstableSampleTime) {
  const VerifyResult r = Verify({62.61, 80.0102, 0.0}, 2e-3);
  EXPECT_FALSE(r.stable);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("unstable"), std::string::npos) << r.warnings[0];
}

}  // namespace
}  // namespace pzt

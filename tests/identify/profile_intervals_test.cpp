// ProfileIntervals against closed forms. The cost
//   C(x0, x1) = 1/2 [(exp(x0) - A)^2 / s^2 + (x1 - x0)^2]
// over a logarithmic parameter a = exp(x0) and a nuisance x1 has the profile (x1 refitted to
// x0) C_p(a) = 1/2 (a - A)^2 / s^2 with unit residual variance: the interval at level z is
// exactly a in [A - z s, A + z s], symmetric in a. The Jacobian's, exp(x0 +- z sigma), is
// symmetric in log a and misses that where s is not small against A.

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "pzt/identify/profile_intervals.hpp"

namespace pzt::identify {
namespace {

constexpr double kA = 0.3;

struct OneParameterFit {
  double physical[1] = {std::log(kA)};
  double nuisance[1] = {std::log(kA)};
  std::vector<FreeCoordinate> free;
  Uncertainty u;
  // hessian: of the cost at the minimum in (x0, x1).
  explicit OneParameterFit(double h00) {
    free = {{physical, 0, "a", kA, true, 1.0}, {nuisance, 0, "x1", std::log(kA), false, 1.0}};
    // Covariance = inverse of [[h00 + 1, -1], [-1, 1]].
    const double det = h00;
    u.available = true;
    u.names = {"a", "x1"};
    u.value = {kA, std::log(kA)};
    u.solver_covariance.resize(2, 2);
    u.solver_covariance << 1.0 / det, 1.0 / det, 1.0 / det, (h00 + 1.0) / det;
    u.residual_variance = 1.0;
    u.simultaneous_family = 1;
    u.simultaneous_z = BonferroniZ(1);
    const double sigma = std::sqrt(u.solver_covariance(0, 0));
    u.ci_low = {kA * std::exp(-1.96 * sigma), 0.0};
    u.ci_high = {kA * std::exp(1.96 * sigma), 0.0};
    u.simultaneous_low = {kA * std::exp(-u.simultaneous_z * sigma), std::nan("")};
    u.simultaneous_high = {kA * std::exp(u.simultaneous_z * sigma), std::nan("")};
    u.profiled.assign(2, false);
  }
  std::vector<double> Hat() const { return {std::log(kA), std::log(kA)}; }
};

TEST(identify_ProfileIntervals, NonQuadraticCostGetsTheProfileEnds) {
  const double s = 0.1;
  OneParameterFit setup(kA * kA / (s * s));  // d2/dx0^2 of (exp(x0) - A)^2 / 2 s^2 at the minimum
  int refits = 0;
  ProfileCallbacks callbacks{
      [&](const std::vector<double>& x) {
        return 0.5 * (std::pow(std::exp(x[0]) - kA, 2) / (s * s) + std::pow(x[1] - x[0], 2));
      },
      [&](int i, const std::vector<double>& x) {
        EXPECT_EQ(i, 0);  // only the family's parameter is profiled
        ++refits;
        return 0.5 * std::pow(std::exp(x[0]) - kA, 2) / (s * s);
      }};
  const double jacobian_high = setup.u.ci_high[0], jacobian_high_sim = setup.u.simultaneous_high[0];
  const ProfileReport report =
      ProfileIntervals(callbacks, setup.free, setup.physical, {}, setup.Hat(), 0.0, &setup.u);
  ASSERT_EQ(report.profiled, std::vector<std::string>{"a"});
  EXPECT_TRUE(setup.u.profiled[0]);
  EXPECT_FALSE(setup.u.profiled[1]);
  EXPECT_TRUE(report.unbounded.empty());
  EXPECT_TRUE(report.lower_cost_along.empty());
  EXPECT_EQ(report.refits, refits);
  const double z = BonferroniZ(1);
  // The low side is flatter than the Jacobian's picture: the profile end, within the 3 % chi
  // tolerance (0.03 z s in a), where the Jacobian's was 0.3 exp(-1.96 / 3) = 0.156.
  EXPECT_NEAR(setup.u.simultaneous_low[0], kA - z * s, 0.03 * z * s);
  EXPECT_NEAR(setup.u.ci_low[0], kA - 1.96 * s, 0.03 * z * s);
  // The high side is steeper (profile end 0.496 inside the Jacobian's 0.575): the profile only
  // widens, so the Jacobian's end stays.
  EXPECT_EQ(setup.u.simultaneous_high[0], jacobian_high_sim);
  EXPECT_EQ(setup.u.ci_high[0], jacobian_high);
}

TEST(identify_ProfileIntervals, QuadraticCostKeepsTheJacobianEndsWithoutRefits) {
  // C = 1/2 [h (x0 - x0^)^2 + (x1 - x0)^2]: exactly quadratic in the solver coordinates.
  const double h = 9.0;
  OneParameterFit setup(h);
  const Uncertainty before = setup.u;
  const double x0 = std::log(kA);
  ProfileCallbacks callbacks{[&](const std::vector<double>& x) {
                               return 0.5 * (h * std::pow(x[0] - x0, 2) + std::pow(x[1] - x[0], 2));
                             },
                             [&](int, const std::vector<double>&) {
                               ADD_FAILURE() << "a quadratic cost needs no refit";
                               return 0.0;
                             }};
  const ProfileReport report =
      ProfileIntervals(callbacks, setup.free, setup.physical, {}, setup.Hat(), 0.0, &setup.u);
  EXPECT_TRUE(report.profiled.empty());
  EXPECT_EQ(report.refits, 0);
  EXPECT_EQ(setup.u.ci_low[0], before.ci_low[0]);
  EXPECT_EQ(setup.u.simultaneous_high[0], before.simultaneous_high[0]);
}

TEST(identify_ProfileIntervals, AFlatSideIsOpenAndALowerCostIsReported) {
  // Below the estimate the cost never rises (a = 0 explains the data as well): the low end is
  // unbounded. Far above it lies a deeper minimum: a refit there has a lower cost.
  OneParameterFit setup(9.0);
  const double x0 = std::log(kA);
  auto profile = [&](double x) {
    if (x < x0) return 0.0;
    const double up = 0.5 * 9.0 * std::pow(x - x0, 2);
    return x - x0 > 0.5 ? up - 20.0 : up;  // 0.5 = 1.5 standard errors
  };
  ProfileCallbacks callbacks{
      [&](const std::vector<double>& x) { return profile(x[0]) + 0.5 * std::pow(x[1] - x[0], 2); },
      [&](int, const std::vector<double>& x) { return profile(x[0]); }};
  const ProfileReport report =
      ProfileIntervals(callbacks, setup.free, setup.physical, {}, setup.Hat(), 0.0, &setup.u);
  EXPECT_EQ(report.unbounded, std::vector<std::string>{"a"});
  EXPECT_EQ(setup.u.simultaneous_low[0], 0.0);  // a logarithmic parameter's open low end
  EXPECT_EQ(setup.u.ci_low[0], 0.0);
  EXPECT_EQ(report.lower_cost_along, "a");
  EXPECT_LT(report.lower_cost, -1.0);
}

TEST(identify_ProfileIntervals, AWallBoundsTheEndBeforeIt) {
  // Flat above the estimate up to a wall (a bound, or where the model cannot be evaluated) at
  // 3.6 standard errors: the high end lies at the wall (the first point found beyond it, by
  // bisection), not further out and not open.
  OneParameterFit setup(9.0);
  const double x0 = std::log(kA), wall = x0 + 1.2;  // sigma = 1/3
  auto profile = [&](double x) -> double {
    if (x > wall) return INFINITY;
    return x < x0 ? 0.5 * 9.0 * std::pow(x - x0, 2) : 0.0;
  };
  ProfileCallbacks callbacks{
      [&](const std::vector<double>& x) { return profile(x[0]) + 0.5 * std::pow(x[1] - x[0], 2); },
      [&](int, const std::vector<double>& x) { return profile(x[0]); }};
  ProfileOptions options;
  options.max_refits = 10;
  const ProfileReport report = ProfileIntervals(callbacks, setup.free, setup.physical, {},
                                                setup.Hat(), 0.0, &setup.u, options);
  EXPECT_TRUE(report.unbounded.empty());
  EXPECT_LE(setup.u.simultaneous_high[0], std::exp(wall + 0.02));
  EXPECT_GT(setup.u.simultaneous_high[0], std::exp(wall - 0.1));
}

}  // namespace
}  // namespace pzt::identify

// The kernel runs with ceres::Jet: values agree with double runs and derivatives with finite
// differences.

#include <array>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "pzt/core/hysteresis.hpp"
#include "test_util.hpp"

namespace pzt {
namespace {

using J = ceres::Jet<double, 3>;

LoopSpec<J> JetSpec(const LoopSpec<double>& d, const PidGains& g) {
  return LoopSpecWithGains<J>(d, {J(g.kp, 0), J(g.ki, 1), J(g.kd, 2)});
}

SimulationOptions Tight() {
  SimulationOptions o;
  o.integrator.relative_tolerance = o.integrator.absolute_tolerance = 1e-10;
  return o;
}

double IaeFor(const LoopSpec<double>& base, const PidGains& g, const SimulationOptions& o) {
  LoopSpec<double> s = base;
  s.gains = g;
  return SimulateLoop(s, o).indices[IndexKind::kIAE];
}

// dIAE/dKp, dKi, dKd by central differences of tight runs, with steps of 1e-5 of each gain:
// small, because IAE has kinks in the gains where zero crossings of e appear.
std::array<double, 3> CentralDifferences(const LoopSpec<double>& spec, const PidGains& g) {
  std::array<double, 3> fd{};
  for (int i = 0; i < 3; ++i) {
    PidGains up = g, down = g;
    double* u[3] = {&up.kp, &up.ki, &up.kd};
    double* dn[3] = {&down.kp, &down.ki, &down.kd};
    const double step = 1e-5 * *u[i];
    *u[i] += step;
    *dn[i] -= step;
    fd[i] = (IaeFor(spec, up, Tight()) - IaeFor(spec, down, Tight())) / (2 * step);
  }
  return fd;
}

// Tolerances relative to the natural scale IAE / gain, as the Ki sensitivity is weak.
double GradientScale(double fd, double iae, const PidGains& g, int i) {
  const double gains[3] = {g.kp, g.ki, g.kd};
  return std::max(std::abs(fd), iae / gains[i]);
}

// The Jet run's IAE gradient in the gains against central differences, within `relative` of
// GradientScale.
void ExpectIaeGradientNearDifferences(const LoopSpec<double>& spec, const PidGains& g,
                                      const SimulationOptions& options, double relative) {
  const auto jet = SimulateLoop(JetSpec(spec, g), options);
  ASSERT_TRUE(jet.ok());
  const auto fd = CentralDifferences(spec, g);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(jet.indices[IndexKind::kIAE].v[i], fd[i],
                relative * GradientScale(fd[i], jet.indices[IndexKind::kIAE].a, g, i))
        << "gain " << i;
}

TEST(core_Jet, HybridStepAgreesWithDoubleAndDifferentiatesTheGains) {
  const PidGains g{62.61, 80.0102, 0.0301};
  const auto spec = testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0), g);
  const auto dbl = SimulateLoop(spec, SimulationOptions{});
  const auto jet = SimulateLoop(JetSpec(spec, g), SimulationOptions{});
  // The Jet run also controls the error of the derivatives, so it takes its own (smaller)
  // steps: values agree to the tolerance, not to rounding.
  EXPECT_GE(jet.stats.steps, dbl.stats.steps);
  EXPECT_NEAR(jet.indices[IndexKind::kIAE].a, dbl.indices[IndexKind::kIAE],
              1e-6 * dbl.indices[IndexKind::kIAE]);
  EXPECT_NEAR(jet.indices[IndexKind::kITSE].a, dbl.indices[IndexKind::kITSE],
              1e-6 * dbl.indices[IndexKind::kITSE]);
  // The derivative is that of the discrete solution; it converges with the tolerance to the
  // derivative of the exact one, which central differences of tight runs approximate.
  const auto tight = SimulateLoop(JetSpec(spec, g), Tight());
  const auto fd = CentralDifferences(spec, g);
  for (int i = 0; i < 3; ++i) {
    const double scale = GradientScale(fd[i], dbl.indices[IndexKind::kIAE], g, i);
    EXPECT_NEAR(tight.indices[IndexKind::kIAE].v[i], fd[i], 1e-3 * scale) << "gain " << i;
    EXPECT_NEAR(jet.indices[IndexKind::kIAE].v[i], fd[i], 2e-3 * scale) << "gain " << i;
  }
}

TEST(core_Jet, GradientStaysAccurateForLargeGains) {
  // Kp = 300 makes the loop stiff enough that sensitivities left out of the error control blow
  // up (1e66 where central differences give 1e-4): the integrator controls them too.
  const PidGains g{300.0, 0.0365, 0.0503};
  const auto spec = testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0), g);
  ExpectIaeGradientNearDifferences(spec, g, SimulationOptions{}, 1e-2);
}

TEST(core_Jet, RosenbrockDifferentiatesTheGains) {
  // The W-method solves the derivative parts with the values' Jacobian; with their error
  // controlled they converge to the derivative of the exact solution as the values do.
  const PidGains g{62.61, 80.0102, 0.0301};
  const auto spec = testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0), g);
  SimulationOptions o;
  o.integrator.method = IntegratorMethod::kRosenbrock34;
  o.integrator.relative_tolerance = o.integrator.absolute_tolerance = 1e-6;
  ExpectIaeGradientNearDifferences(spec, g, o, 2e-3);
}

TEST(core_Jet, HysteresisUpdateDifferentiatesTheParameters) {
  using J1 = ceres::Jet<double, 1>;
  for (double du : {80.0, -30.0, 5.0}) {
    for (double h0 : {-2e-6, 0.0, 3e-6}) {
      StageParameters<J1> p = StageParams{}.Cast<J1>();
      p.beta_per_V = J1(0.0335, 0);
      const J1 h = AdvanceHysteresis(HysteresisCoefficients<J1>::FromStage(p), J1(h0), J1(du));
      auto value = [&](double beta) {
        StageParams q;
        q.beta_per_V = beta;
        return AdvanceHysteresis(HysteresisCoefficients<double>::FromStage(q), h0, du);
      };
      const double eps = 1e-7;
      const double fd = (value(0.0335 + eps) - value(0.0335 - eps)) / (2 * eps);
      EXPECT_NEAR(h.v[0], fd, 1e-5 * std::abs(fd) + 1e-15) << du << " " << h0;
    }
  }
}

TEST(core_Jet, OpenLoopTriangleDifferentiatesD) {
  using J1 = ceres::Jet<double, 1>;
  const auto spec =
      testing::ThesisLoop(LoopMode::kOpenLoop, std::make_shared<TriangleSignal>(80.0, 1.0));
  LoopSpec<J1> j;
  j.plant = spec.plant.Cast<J1>();
  j.plant.d_m_per_V = J1(spec.plant.d_m_per_V, 0);
  j.model = j.plant;
  j.controller = spec.controller;
  j.reference = spec.reference;
  j.observer_gain = spec.observer_gain;
  SimulationOptions opt;
  opt.t_end_s = 0.5;
  const auto r = SimulateLoop(j, opt);
  auto x_end = [&](double d) {
    LoopSpec<double> s = spec;
    s.plant.d_m_per_V = s.model.d_m_per_V = d;
    return SimulateLoop(s, opt).final_x_m;
  };
  const double d = spec.plant.d_m_per_V, eps = 1e-6 * d;
  const double fd = (x_end(d + eps) - x_end(d - eps)) / (2 * eps);
  EXPECT_NEAR(r.final_x_m.v[0], fd, 1e-5 * std::abs(fd));
}

}  // namespace
}  // namespace pzt

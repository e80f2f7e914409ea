// Accuracy of the integrators is controlled and converges at the expected rate.

#include "pzt/core/integrator.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace pzt {
namespace {

using testing::RelativelyNear;

// The parts of the System concept a plain ODE without memory or breakpoints does not use.
struct PlainOde {
  using Scalar = double;
  template <class State>
  double MemoryInput(double, Side, const State&) const {
    return 0.0;
  }
  template <class State>
  void AcceptStep(double, State&) {}
  template <class State>
  void Restart(double, State&) {}
  double NextBreakpoint(double) const { return kNoBreakpoint; }
  double ErrorScale(int) const { return 1.0; }
  template <class State>
  bool Diverged(const State&) const {
    return false;
  }
};

// y'' = -w^2 y, y(0) = 1: y = cos(w t). No memory, no breakpoints. Errors are measured at
// t = 0.8, away from the extrema where the phase error would vanish to first order.
struct Oscillator : PlainOde {
  static constexpr int kStates = 2;
  using State = std::array<double, 2>;
  double w = 2 * M_PI;
  double Derivatives(double, Side, const State& y, State& dy) const {
    dy[0] = y[1];
    dy[1] = -w * w * y[0];
    return 0.0;
  }
  int ActiveStates() const { return kStates; }
};

double OscillatorError(const IntegratorOptions& opt) {
  Oscillator osc;
  Oscillator::State y{1.0, 0.0};
  Integrate(osc, y, 0.0, 0.8, opt, {}, [](double, Side, const Oscillator::State&) {});
  return std::abs(y[0] - std::cos(osc.w * 0.8));
}

TEST(core_Integrator, RungeKutta4ConvergesAtFourthOrder) {
  IntegratorOptions opt;
  opt.method = IntegratorMethod::kRungeKutta4;
  opt.fixed_step_s = 1e-2;
  const double e1 = OscillatorError(opt);
  opt.fixed_step_s = 5e-3;
  const double e2 = OscillatorError(opt);
  EXPECT_NEAR(e1 / e2, 16.0, 1.0);
}

// The oscillator's error stays within 100x the tolerance and falls with it.
void ExpectErrorFollowsTheTolerance(IntegratorMethod method) {
  IntegratorOptions opt;
  opt.method = method;
  double previous = 1.0;
  for (double tol : {1e-4, 1e-6, 1e-8, 1e-10}) {
    opt.relative_tolerance = opt.absolute_tolerance = tol;
    const double e = OscillatorError(opt);
    EXPECT_LT(e, 100 * tol) << tol;
    EXPECT_LT(e, previous) << tol;
    previous = e;
  }
}

TEST(core_Integrator, DormandPrinceErrorFollowsTheTolerance) {
  ExpectErrorFollowsTheTolerance(IntegratorMethod::kDormandPrince45);
}

TEST(core_Integrator, RosenbrockErrorFollowsTheTolerance) {
  ExpectErrorFollowsTheTolerance(IntegratorMethod::kRosenbrock34);
}

// Prothero-Robinson: y' = lambda (y - g) + g' with g = sin(t) has the solution y = g from
// y(0) = 0, and for lambda = -1e6 an explicit method needs ~1e6 steps per second to stay
// stable. A method not limited by stiffness follows g with steps set by g alone.
struct ProtheroRobinson : PlainOde {
  static constexpr int kStates = 1;
  using State = std::array<double, 1>;
  double lambda = -1e6;
  double Derivatives(double t, Side, const State& y, State& dy) const {
    dy[0] = lambda * (y[0] - std::sin(t)) + std::cos(t);
    return 0.0;
  }
  int ActiveStates() const { return kStates; }
};

TEST(core_Integrator, RosenbrockIsNotLimitedByStiffness) {
  ProtheroRobinson system;
  ProtheroRobinson::State y{0.0};
  IntegratorOptions opt;
  opt.method = IntegratorMethod::kRosenbrock34;
  opt.relative_tolerance = opt.absolute_tolerance = 1e-6;
  const auto stats = Integrate(system, y, 0.0, 2.0, opt, {}, [](double, Side, const auto&) {});
  EXPECT_EQ(stats.status, IntegrationStatus::kSuccess);
  EXPECT_LT(stats.steps, 300);
  EXPECT_NEAR(y[0], std::sin(2.0), 1e-6);
}

TEST(core_Integrator, DenseOutputAgreesWithTheSolution) {
  Oscillator osc;
  Oscillator::State y{1.0, 0.0};
  IntegratorOptions opt;
  opt.relative_tolerance = opt.absolute_tolerance = 1e-9;
  OutputSchedule schedule;
  schedule.interval_s = 0.01;
  int outputs = 0;
  double worst = 0.0;
  Integrate(osc, y, 0.0, 1.0, opt, schedule, [&](double t, Side, const Oscillator::State& s) {
    ++outputs;
    worst = std::max(worst, std::abs(s[0] - std::cos(osc.w * t)));
  });
  EXPECT_EQ(outputs, 101);
  EXPECT_LT(worst, 1e-7);
}

// The hybrid 80 V step: the adaptive run at the default tolerance gives IAE within 1e-5 of a
// fine fixed-step reference, and the reference itself has converged.
TEST(core_Integrator, HybridStepIndicesConverge) {
  const auto spec = testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0));
  SimulationOptions fine;
  fine.integrator.method = IntegratorMethod::kRungeKutta4;
  fine.integrator.fixed_step_s = 2e-6;
  const auto r2 = SimulateLoop(spec, fine);
  fine.integrator.fixed_step_s = 1e-6;
  const auto r1 = SimulateLoop(spec, fine);
  EXPECT_TRUE(RelativelyNear(r2.indices[IndexKind::kIAE], r1.indices[IndexKind::kIAE], 1e-7));
  const auto adaptive = SimulateLoop(spec, SimulationOptions{});
  EXPECT_TRUE(RelativelyNear(adaptive.indices[IndexKind::kIAE], r1.indices[IndexKind::kIAE], 1e-5));
  EXPECT_TRUE(RelativelyNear(adaptive.indices[IndexKind::kISE], r1.indices[IndexKind::kISE], 1e-5));
  EXPECT_TRUE(
      RelativelyNear(adaptive.indices[IndexKind::kITAE], r1.indices[IndexKind::kITAE], 1e-5));
  EXPECT_TRUE(
      RelativelyNear(adaptive.indices[IndexKind::kITSE], r1.indices[IndexKind::kITSE], 1e-5));
  // Tightening the tolerance moves the result towards the reference.
  SimulationOptions tight;
  tight.integrator.relative_tolerance = tight.integrator.absolute_tolerance = 1e-10;
  const auto t = SimulateLoop(spec, tight);
  EXPECT_TRUE(RelativelyNear(t.indices[IndexKind::kIAE], r1.indices[IndexKind::kIAE], 1e-6));
}

// The Rosenbrock method on the hybrid step converges to the tolerance-1e-12 reference of the
// explicit method (an independent integration), and lands on the corners of a triangle.
TEST(core_Integrator, RosenbrockHybridStepConvergesToTheReference) {
  const auto spec = testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0));
  SimulationOptions reference;
  reference.integrator.method = IntegratorMethod::kDormandPrince45;
  reference.integrator.relative_tolerance = reference.integrator.absolute_tolerance = 1e-12;
  const auto r = SimulateLoop(spec, reference);
  double previous = 1.0;
  for (double tol : {1e-6, 1e-8}) {
    SimulationOptions o;
    o.integrator.method = IntegratorMethod::kRosenbrock34;
    o.integrator.relative_tolerance = o.integrator.absolute_tolerance = tol;
    const auto ros = SimulateLoop(spec, o);
    ASSERT_TRUE(ros.ok());
    const double error = std::abs(ros.indices[IndexKind::kIAE] - r.indices[IndexKind::kIAE]) /
                         r.indices[IndexKind::kIAE];
    EXPECT_LT(error, 100 * tol) << tol;
    EXPECT_LT(error, previous) << tol;
    previous = error;
    EXPECT_TRUE(
        RelativelyNear(ros.indices[IndexKind::kITSE], r.indices[IndexKind::kITSE], 100 * tol));
  }
}

TEST(core_Integrator, LandsOnBreakpoints) {
  // A triangle's corners are breakpoints: every one must be a step end.
  LoopSpec<double> spec =
      testing::ThesisLoop(LoopMode::kOpenLoop, std::make_shared<TriangleSignal>(80.0, 3.0));
  SimulationOptions opt;
  opt.t_end_s = 1.0;
  opt.output.every_step = true;
  std::vector<double> times;
  SimulateLoop(spec, opt, [&](const LoopSample<double>& s) { times.push_back(s.t_s); });
  for (double corner = 1.0 / 6; corner < 1.0; corner += 1.0 / 6) {
    bool found = false;
    for (double t : times) found = found || std::abs(t - corner) < 1e-12;
    EXPECT_TRUE(found) << "corner " << corner;
  }
}

TEST(core_Integrator, StopsWithStepLimit) {
  const auto spec = testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0));
  SimulationOptions opt;
  opt.integrator.max_steps = 10;
  const auto r = SimulateLoop(spec, opt);
  EXPECT_EQ(r.stats.status, IntegrationStatus::kStepLimit);
  EXPECT_LT(r.stats.t_end_s, 1.0);
}

TEST(core_Integrator, ReportsDivergence) {
  // A negative proportional gain large enough to make the loop unstable.
  const auto spec =
      testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(80.0), {-5.0, 0.0, 0.0});
  const auto r = SimulateLoop(spec, SimulationOptions{});
  EXPECT_EQ(r.stats.status, IntegrationStatus::kDiverged);
  EXPECT_TRUE(std::isfinite(r.indices[IndexKind::kIAE]));
}

}  // namespace
}  // namespace pzt

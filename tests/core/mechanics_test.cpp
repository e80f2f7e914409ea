// The linear mechanics against the closed-form step response, with the hysteresis switched off.

#include <cmath>

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace pzt {
namespace {

// x(t) for m x'' + b x' + k x = k d A from rest (overdamped: two real poles).
double ClosedFormStep(const StageParams& p, double amplitude_V, double t) {
  const double a = p.b_Ns_per_m / p.m_kg, w2 = p.k_N_per_m / p.m_kg;
  const double disc = std::sqrt(a * a / 4 - w2);
  const double l1 = -a / 2 + disc, l2 = -a / 2 - disc;
  const double x_inf = p.d_m_per_V * amplitude_V;
  return x_inf * (1.0 - (l2 * std::exp(l1 * t) - l1 * std::exp(l2 * t)) / (l2 - l1));
}

LoopSpec<double> LinearStage(SignalPtr reference) {
  LoopSpec<double> spec;
  spec.plant.alpha = 1e-300;  // h stays ~0: the mechanics alone
  spec.model = spec.plant;
  spec.controller.mode = LoopMode::kOpenLoop;
  spec.reference = std::move(reference);
  return PrepareLoopSpec(spec);
}

TEST(core_Mechanics, OpenLoopStepMatchesTheClosedForm) {
  const auto spec = LinearStage(std::make_shared<StepSignal>(80.0));
  Trace trace;
  SimulateTrace(spec, testing::TraceEvery(1e-4, 0.1), &trace);
  double worst = 0.0;
  for (size_t i = 0; i < trace.size(); ++i)
    worst =
        std::max(worst, std::abs(trace.x_m[i] - ClosedFormStep(spec.plant, 80.0, trace.t_s[i])));
  // Relative to the 72 um stroke.
  EXPECT_LT(worst / (spec.plant.d_m_per_V * 80.0), 1e-6);
}

TEST(core_Mechanics, StepAtLaterTimeIsAJump) {
  const double t0 = 0.02;
  const auto spec = LinearStage(std::make_shared<StepSignal>(80.0, t0));
  Trace trace;
  SimulateTrace(spec, testing::TraceEvery(1e-4, 0.06), &trace);
  for (size_t i = 0; i < trace.size(); ++i) {
    const double t = trace.t_s[i];
    const double expected = t <= t0 ? 0.0 : ClosedFormStep(spec.plant, 80.0, t - t0);
    ASSERT_NEAR(trace.x_m[i], expected, 1e-6 * spec.plant.d_m_per_V * 80.0) << "t = " << t;
  }
}

TEST(core_Mechanics, OpenLoopPolesAreThoseOfModelMd) {
  const StageParams p;
  const double a = p.b_Ns_per_m / p.m_kg, w2 = p.k_N_per_m / p.m_kg;
  const double disc = std::sqrt(a * a / 4 - w2);
  EXPECT_NEAR(-a / 2 - disc, -1946.8, 0.1);
  EXPECT_NEAR(-a / 2 + disc, -71.0, 0.1);
  EXPECT_NEAR(a / (2 * std::sqrt(w2)), 2.71, 0.01);  // damping ratio
}

}  // namespace
}  // namespace pzt

// The sampled-data loop propagates the plant exactly between samples: against an independent
// integration of the same held-input plant at tolerance 1e-12.

#include "pzt/core/sampled_data.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/core/hysteresis.hpp"
#include "test_util.hpp"

namespace pzt {
namespace {

using testing::RelativelyNear;

// The plant with a held input and the indices as states, for the integrator.
class HeldInputStage {
 public:
  using Scalar = double;
  static constexpr int kStates = 6;  // x, x', IAE, ISE, ITAE, ITSE
  using State = std::array<double, kStates>;
  HeldInputStage(const StageParams& plant, double inv_d, SignalPtr reference)
      : motion_(plant), inv_d_(inv_d), reference_(std::move(reference)) {}
  void Hold(double u_V, double h_m) { u_ = u_V, h_ = h_m; }
  double Derivatives(double t, Side side, const State& y, State& dy) const {
    dy[0] = y[1];
    dy[1] = motion_.Acceleration(y[0], y[1], u_, h_);
    const double e = reference_->Value(t, side) - y[0] * inv_d_;
    dy[2] = std::abs(e);
    dy[3] = e * e;
    dy[4] = t * std::abs(e);
    dy[5] = t * e * e;
    return u_;
  }
  double MemoryInput(double, Side, const State&) const { return u_; }
  int ActiveStates() const { return kStates; }
  void AcceptStep(double, State&) {}
  void Restart(double, State&) {}
  double NextBreakpoint(double t) const { return reference_->NextBreakpoint(t); }
  double ErrorScale(int i) const { return i == 0 ? 1e-6 : 1e-3; }
  bool Diverged(const State&) const { return false; }

 private:
  StageMotion<double> motion_;
  double inv_d_, u_ = 0, h_ = 0;
  SignalPtr reference_;
};

// A discrete PI controller with feedforward of the reference, as a deployed one runs.
SampledController PiController(double ts, double inv_d) {
  auto integral = std::make_shared<double>(0.0);
  return [=](double, double u_ref, double y_m) {
    const double e = u_ref - y_m * inv_d;
    *integral += 200.0 * ts * e;
    return u_ref + 20.0 * e + *integral;
  };
}

Indices Reference(const StageParams& plant, SignalPtr reference, double ts, double t_end_s,
                  double* final_x_m) {
  const double inv_d = 1.0 / plant.d_m_per_V;
  HeldInputStage stage(plant, inv_d, reference);
  const auto hyst = HysteresisCoefficients<double>::FromStage(plant);
  const SampledController controller = PiController(ts, inv_d);
  IntegratorOptions tight;
  tight.method = IntegratorMethod::kDormandPrince45;
  tight.relative_tolerance = tight.absolute_tolerance = 1e-12;
  HeldInputStage::State y{};
  double h = 0, u_prev = 0;
  for (long k = 0; k * ts < t_end_s - 1e-12; ++k) {
    const double t0 = k * ts, t1 = std::min(t_end_s, (k + 1) * ts);
    const double u = controller(t0, reference->Value(t0, Side::kRight), y[0]);
    if (k > 0) h = AdvanceHysteresis(hyst, h, u - u_prev);
    u_prev = u;
    stage.Hold(u, h);
    Integrate(stage, y, t0, t1, tight, {}, [](double, Side, const HeldInputStage::State&) {});
  }
  *final_x_m = y[0];
  Indices out;
  out[IndexKind::kIAE] = y[2];
  out[IndexKind::kISE] = y[3];
  out[IndexKind::kITAE] = y[4];
  out[IndexKind::kITSE] = y[5];
  return out;
}

void ExpectExact(SignalPtr reference, double ts, double t_end_s) {
  const StageParams plant;
  double x_ref;
  const Indices expected = Reference(plant, reference, ts, t_end_s, &x_ref);
  SimulationOptions o;
  o.t_end_s = t_end_s;
  const auto r = SimulateSampledData(plant, plant.d_m_per_V, reference,
                                     PiController(ts, 1.0 / plant.d_m_per_V), ts, o);
  ASSERT_EQ(r.status, IntegrationStatus::kSuccess);
  EXPECT_TRUE(RelativelyNear(r.indices[IndexKind::kIAE], expected[IndexKind::kIAE], 1e-8));
  EXPECT_TRUE(RelativelyNear(r.indices[IndexKind::kISE], expected[IndexKind::kISE], 1e-8));
  EXPECT_TRUE(RelativelyNear(r.indices[IndexKind::kITAE], expected[IndexKind::kITAE], 1e-8));
  EXPECT_TRUE(RelativelyNear(r.indices[IndexKind::kITSE], expected[IndexKind::kITSE], 1e-8));
  EXPECT_EQ(r.trace.size(), static_cast<size_t>(std::ceil(t_end_s / ts - 1e-9)));
}

TEST(core_SampledData, ExactPropagationAgreesWithATightIntegration) {
  ExpectExact(std::make_shared<StepSignal>(80.0), 1e-4, 0.2);
}

TEST(core_SampledData, SlowSamplingAndAnOffGridBreakpointStayExact) {
  // Ts = 1 ms is two plant time constants; the step at 2.345 ms and the horizon end fall
  // between samples.
  ExpectExact(std::make_shared<StepSignal>(80.0, 2.345e-3, 10.0), 1e-3, 0.0505);
}

TEST(core_SampledData, TriangleReference) {
  ExpectExact(std::make_shared<TriangleSignal>(80.0, 10.0), 2e-4, 0.1);
}

TEST(core_SampledData, ReportsDivergence) {
  const StageParams plant;
  SimulationOptions o;
  const auto unstable = [](double, double u_ref, double y_m) {
    return u_ref - 5000.0 * (u_ref - y_m / 9.013e-7);
  };
  const auto r = SimulateSampledData(plant, plant.d_m_per_V, std::make_shared<StepSignal>(80.0),
                                     unstable, 1e-3, o);
  EXPECT_EQ(r.status, IntegrationStatus::kDiverged);
  EXPECT_TRUE(std::isfinite(r.indices[IndexKind::kIAE]));
}

TEST(core_SampledData, FromRestTheFirstHeldVoltageIsAStepFromZero) {
  // 80 V held in open loop. From rest the hysteresis takes the 0 -> 80 V step (5.40 um on the
  // thesis stage, docs/model.md) and the stage settles at d u - h; from the first command the
  // path starts at 80 V (h = 0) and the stage settles at d u.
  const StageParams plant;
  SimulationOptions o;
  o.t_end_s = 0.5;
  const auto hold = [](double, double u_ref, double) { return u_ref; };
  const auto reference = std::make_shared<StepSignal>(80.0);
  const auto rest = SimulateSampledData(plant, plant.d_m_per_V, reference, hold, 1e-4, o,
                                        SampledStart::kRestAtZero);
  const auto first = SimulateSampledData(plant, plant.d_m_per_V, reference, hold, 1e-4, o,
                                         SampledStart::kFirstCommand);
  EXPECT_NEAR(rest.trace.h_m.front() * 1e6, 5.40, 0.005);
  EXPECT_EQ(first.trace.h_m.front(), 0.0);
  EXPECT_TRUE(RelativelyNear(first.trace.x_m.back(), plant.d_m_per_V * 80, 1e-6));
  EXPECT_TRUE(
      RelativelyNear(rest.trace.x_m.back(), plant.d_m_per_V * 80 - rest.trace.h_m.front(), 1e-6));
  EXPECT_EQ(ParseSampledStart(SampledStartName(SampledStart::kRestAtZero)),
            SampledStart::kRestAtZero);
  EXPECT_THROW(ParseSampledStart("at-rest"), InvalidArgument);
}

}  // namespace
}  // namespace pzt

// The targets' laws against hand-worked samples of their sources (control_toolbox Pid +
// pid_controller per distribution, LinuxCNC pid.c), their limits, and the verification that
// runs them.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "pzt/core/errors.hpp"
#include "pzt/core/sampled_data.hpp"
#include "pzt/export/controller_export.hpp"
#include "pzt/export/targets.hpp"
#include "pzt/export/verify.hpp"

namespace pzt {
namespace {

constexpr double kD = 9.013e-7;  // the thesis' d [m/V]
constexpr double kTs = 1e-4;

ExportSpec Spec(LoopMode mode, double u_min, double u_max, AntiWindup aw = AntiWindup::kClamping) {
  ControllerOptions c;
  c.mode = mode;
  c.u_min_V = u_min;
  c.u_max_V = u_max;
  c.anti_windup = aw;
  DiscretizationOptions o;
  o.sample_time_s = kTs;
  ExportSpec s;
  s.design = DesignDiscreteController(c, {62.61, 80.0102, 0.0301}, StageParams{}, o);
  s.unit = LengthUnit::kMicrometre;
  s.reference_min_V = 0;
  s.reference_max_V = 80;
  return s;
}

TEST(export_Ros2Law, JazzyIntegratesAfterTheOutputAndAddsTheFeedforwardAfterTheClamp) {
  ExportSpec s = Spec(LoopMode::kHybrid, -1e3, 1e3, AntiWindup::kNone);
  const Ros2Parameters p = Ros2ParametersFor(s);
  EXPECT_DOUBLE_EQ(p.p, 62.61 / (kD * 1e6));
  EXPECT_DOUBLE_EQ(p.u_clamp_max, 1e3 - 80);  // room for the feedforward of the range
  EXPECT_DOUBLE_EQ(p.u_clamp_min, -1e3);
  Ros2Law law(p, kD * 1e6, 1e6, kTs);
  // Sample 0: reference 1 V = 0.9013 um, stage at 0.5 um; the Pid's last error is 0 (kick).
  const double r0 = 1 * kD * 1e6, e0 = r0 - 0.5;
  EXPECT_NEAR(law.Step(1, 0.5e-6), p.feedforward_gain * r0 + p.p * e0 + p.d * e0 / kTs, 1e-9);
  // Sample 1: forward Euler, the i term holds the previous sample's error.
  const double e1 = r0 - 0.6;
  EXPECT_NEAR(law.Step(1, 0.6e-6),
              p.feedforward_gain * r0 + p.p * e1 + p.i * kTs * e0 + p.d * (e1 - e0) / kTs, 1e-9);
}

TEST(export_Ros2Law, HumbleIntegratesFirstAndClampsOnlyTheIntegral) {
  ExportSpec s = Spec(LoopMode::kPid, -30, 150, AntiWindup::kNone);
  s.ros_distro = RosDistro::kHumble;
  const Ros2Parameters p = Ros2ParametersFor(s);
  EXPECT_TRUE(std::isinf(p.u_clamp_max));
  EXPECT_FALSE(p.total_within_limits);
  EXPECT_FALSE(p.antiwindup);
  Ros2Law law(p, kD * 1e6, 1e6, kTs);
  const double e0 = 5.0;  // um
  const double u0 = law.Step(5.0 / (kD * 1e6), 0.0);
  EXPECT_NEAR(u0, p.p * e0 + p.i * kTs * e0 + p.d * e0 / kTs, 1e-9 * std::abs(u0));
  EXPECT_GT(u0, 150.0);  // humble cannot hold the limit
}

// control_toolbox (humble) Pid::computeCommand, transcribed afresh from its source for the
// test: i_error += dt e; with antiwindup the integrated error itself is clamped to
// [i_min / i, i_max / i] (sorted), else the i term to [i_min, i_max]; cmd = p e + i_term + d e'.
struct HumblePidReference {
  double p, i, d, i_min, i_max, dt;
  bool antiwindup;
  double i_error = 0, p_error_last = 0;
  double Command(double error) {
    const double error_dot = (error - p_error_last) / dt;
    p_error_last = error;
    i_error += dt * error;
    if (antiwindup && i != 0) {
      const std::pair<double, double> bounds = std::minmax<double>(i_min / i, i_max / i);
      i_error = std::clamp(i_error, bounds.first, bounds.second);
    }
    double i_term = i * i_error;
    if (!antiwindup) i_term = std::clamp(i_term, i_min, i_max);
    return p * error + i_term + d * error_dot;
  }
};

TEST(export_Ros2Law, HumbleWithAntiWindupMatchesTheIndependentLawInClosedLoop) {
  // The integral must act (it was clamped to 0 by a dangling reference): the closed loop under
  // pzt's humble law and under the test's own transcription give the same run, and the
  // integral removes the steady-state error a P+D loop leaves.
  ExportSpec s = Spec(LoopMode::kPid, -30, 150, AntiWindup::kClamping);
  s.ros_distro = RosDistro::kHumble;
  const Ros2Parameters p = Ros2ParametersFor(s);
  ASSERT_TRUE(p.antiwindup);
  const double unit_per_V = kD * 1e6;
  auto reference = std::make_shared<HumblePidReference>(
      HumblePidReference{p.p, p.i, p.d, p.i_clamp_min, p.i_clamp_max, kTs, true});
  const SampledController independent = [reference, unit_per_V](double, double u_ref_V,
                                                                double y_m) {
    const double error = u_ref_V * unit_per_V - y_m * 1e6;
    return std::clamp(reference->Command(error), -30.0, 150.0);
  };
  SimulationOptions sim;
  sim.t_end_s = 0.3;
  auto step = std::make_shared<StepSignal>(80.0);
  const SampledDataResult mine = SimulateSampledData(
      StageParams{}, kD, step, DeployedLaw("ros2", s, false), kTs, sim, SampledStart::kRestAtZero);
  const SampledDataResult theirs = SimulateSampledData(StageParams{}, kD, step, independent, kTs,
                                                       sim, SampledStart::kRestAtZero);
  ASSERT_EQ(mine.trace.u_V.size(), theirs.trace.u_V.size());
  for (size_t k = 0; k < mine.trace.u_V.size(); ++k)
    ASSERT_NEAR(mine.trace.u_V[k], theirs.trace.u_V[k], 1e-9 * 150) << "sample " << k;
  EXPECT_NEAR(mine.indices[IndexKind::kIAE], theirs.indices[IndexKind::kIAE], 1e-12);
  // The integral acts: the final error is below the offset of the same loop without it (the
  // integral's slow zero, Ki / Kp ~ 1.3 rad/s, removes about a third of it in 0.3 s).
  ExportSpec pd = s;
  pd.design = DesignDiscreteController(s.design.controller, {62.61, 0.0, 0.0301}, StageParams{},
                                       s.design.discretization);
  const SampledDataResult no_integral = SimulateSampledData(
      StageParams{}, kD, step, DeployedLaw("ros2", pd, false), kTs, sim, SampledStart::kRestAtZero);
  EXPECT_LT(std::abs(mine.trace.e_V.back()), 0.9 * std::abs(no_integral.trace.e_V.back()));
  // tune --target ros2 --ros-distro humble optimises this law: VerifyExport's discrete index is
  // the same run.
  VerifyOptions v;
  v.t_end_s = 0.3;
  v.target = "ros2";
  EXPECT_NEAR(VerifyExport(s, StageParams{}, v).discrete[IndexKind::kIAE],
              theirs.indices[IndexKind::kIAE], 1e-12);
}

TEST(export_Ros2Law, ClampsKeepTheTotalInsideTheLimitsOverTheReferenceRange) {
  for (RosDistro distro : {RosDistro::kJazzy, RosDistro::kKilted}) {
    ExportSpec s = Spec(LoopMode::kHybrid, -30, 150);
    s.ros_distro = distro;
    const Ros2Parameters p = Ros2ParametersFor(s);
    EXPECT_TRUE(p.total_within_limits);
    Ros2Law law(p, kD * 1e6, 1e6, kTs);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> ref(0, 80), y(-20e-6, 200e-6);
    for (int k = 0; k < 2000; ++k) {
      const double u = law.Step(ref(rng), y(rng));
      EXPECT_GE(u, -30 - 1e-9);
      EXPECT_LE(u, 150 + 1e-9);
    }
  }
  // No room left for the PID: refused with the reason.
  ExportSpec s = Spec(LoopMode::kHybrid, 0, 80);
  EXPECT_THROW(Ros2ParametersFor(s), InvalidArgument);
}

TEST(export_LinuxCncLaw, FollowsPidCAndHoldsAsymmetricLimitsExactly) {
  ExportSpec s = Spec(LoopMode::kHybrid, -30, 150);
  s.unit = LengthUnit::kMillimetre;
  const LinuxCncParameters p = LinuxCncParametersFor(s);
  EXPECT_DOUBLE_EQ(p.p, 62.61 / (kD * 1e3));  // per mm
  EXPECT_DOUBLE_EQ(p.offset_V, 60);
  EXPECT_DOUBLE_EQ(p.max_output_V, 90);
  EXPECT_DOUBLE_EQ(p.bias_V, -60);
  {
    LinuxCncLaw law(p, kD * 1e3, 1e3, kTs);
    // command 1e-4 mm, feedback 0.4e-4 mm; prev_cmd = prev_fb = 0.
    const double cmd = 1e-4, fb = 0.4e-4, e = cmd - fb;
    const double expected =
        -60 + p.p * e + p.i * e * kTs + p.d * (cmd - fb) / kTs + p.ff0 * cmd;  // < 90: no clamp
    ASSERT_LT(std::abs(expected), 90);
    EXPECT_NEAR(law.Step(cmd / (kD * 1e3), fb * 1e-3), expected + 60, 1e-9);
  }
  {
    s.linuxcnc_error_previous_target = true;
    LinuxCncLaw law(LinuxCncParametersFor(s), kD * 1e3, 1e3, kTs);
    const double cmd = 1e-4, fb = 0.4e-4, e = 0.0 - fb;  // against the previous command, 0
    EXPECT_NEAR(law.Step(cmd / (kD * 1e3), fb * 1e-3),
                p.p * e + p.i * e * kTs + p.d * (cmd - fb) / kTs + p.ff0 * cmd, 1e-9);
  }
  LinuxCncLaw law(p, kD * 1e3, 1e3, kTs);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ref(-50, 200), y(-100e-6, 300e-6);
  double lo = 1e9, hi = -1e9;
  for (int k = 0; k < 2000; ++k) {
    const double u = law.Step(ref(rng), y(rng));
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  EXPECT_DOUBLE_EQ(lo, -30);  // both limits reached, neither passed
  EXPECT_DOUBLE_EQ(hi, 150);
  ExportSpec one_sided = Spec(LoopMode::kHybrid, -std::numeric_limits<double>::infinity(), 150);
  EXPECT_THROW(LinuxCncParametersFor(one_sided), InvalidArgument);
}

TEST(export_VerifyExport, EveryTargetsAppliedVoltageStaysInsideTheLimits) {
  for (const char* target : {"pzt", "ros2", "linuxcnc"}) {
    ExportSpec s = Spec(LoopMode::kHybrid, -30, 150);
    VerifyOptions v;
    v.t_end_s = 0.05;
    v.target = target;
    const VerifyResult r = VerifyExport(s, StageParams{}, v);
    EXPECT_TRUE(r.stable) << target;
    EXPECT_GE(r.applied_min_V, -30) << target;
    EXPECT_LE(r.applied_max_V, 150) << target;
    EXPECT_GT(r.discrete[IndexKind::kIAE], 0) << target;
    EXPECT_EQ(r.not_carried.empty(), std::string(target) == "pzt") << target;
  }
}

TEST(export_VerifyExport, CommandsAtALimitUpToRoundingAreInside) {
  EXPECT_FALSE(BeyondLimits(80.00000000000001 + 40, -30, 120));
  EXPECT_FALSE(BeyondLimits(-30 - 1e-14, -30, 120));
  EXPECT_TRUE(BeyondLimits(120.001, -30, 120));
  EXPECT_TRUE(BeyondLimits(-30.001, -30, 120));
  EXPECT_FALSE(BeyondLimits(1e300, -std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::infinity()));
  // The jazzy clamps leave the feedforward its room exactly: no sample reported beyond.
  ExportSpec s = Spec(LoopMode::kHybrid, -30, 150);
  VerifyOptions v;
  v.t_end_s = 0.05;
  v.target = "ros2";
  const VerifyResult r = VerifyExport(s, StageParams{}, v);
  EXPECT_EQ(r.commanded.beyond_limits, 0);
  for (const std::string& w : r.warnings)
    EXPECT_EQ(w.find("outside the limits"), std::string::npos) << w;
}

TEST(export_VerifyExport, SeparatesTheStartAtRestFromTheSampling) {
  // The design starts h = 0 at its first command; the stage at rest at 0 V sees the 0 -> 80 V
  // step's hysteresis first. The sampling part is the like-for-like comparison.
  ExportSpec s = Spec(LoopMode::kHybrid, -30, 150);
  VerifyOptions v;
  v.t_end_s = 0.2;
  v.initial_state = SampledStart::kFirstCommand;
  const VerifyResult first = VerifyExport(s, StageParams{}, v);
  v.initial_state = SampledStart::kRestAtZero;
  const VerifyResult rest = VerifyExport(s, StageParams{}, v);
  EXPECT_DOUBLE_EQ(first.sampling_degradation, first.degradation);
  EXPECT_DOUBLE_EQ(rest.sampling_degradation, first.degradation);
  EXPECT_GT(rest.discrete[IndexKind::kIAE], first.discrete[IndexKind::kIAE]);
  EXPECT_DOUBLE_EQ(rest.continuous[IndexKind::kIAE], first.continuous[IndexKind::kIAE]);
}

TEST(export_VerifyExport, RefusesHorizonsTheSampleTimeCannotHold) {
  ExportSpec s = Spec(LoopMode::kHybrid, -30, 150);
  VerifyOptions v;
  v.t_end_s = kTs / 2;
  EXPECT_THROW(VerifyExport(s, StageParams{}, v), InvalidArgument);
  v.t_end_s = 2e3;  // 2e7 samples
  EXPECT_THROW(VerifyExport(s, StageParams{}, v), InvalidArgument);
}

TEST(export_Ringing, MeasuresAnAlternatingVoltage) {
  std::vector<double> t, u;
  for (int k = 0; k < 101; ++k) {
    t.push_back(k * 1e-3);
    u.push_back(k < 50 ? 80.0 : (k % 2 ? 150.0 : -30.0));
  }
  const Ringing r = MeasureRinging(t, u, 0.05);
  EXPECT_DOUBLE_EQ(r.peak_to_peak_V, 180);
  EXPECT_DOUBLE_EQ(r.total_variation_V, 50 * 180);
  EXPECT_NEAR(r.frequency_Hz, 0.5 * 49 / 0.05, 1e-9);  // 500 Hz, a period of two samples
  EXPECT_NEAR(r.du_rms_V_per_s, 180 / 1e-3, 1e-6);
  const std::vector<double> x = {0, 0.5, 0.99, 1.01, 1.0};
  EXPECT_DOUBLE_EQ(ArrivalTime({0, 1, 2, 3, 4}, x, 1.0), 2);
}

}  // namespace
}  // namespace pzt

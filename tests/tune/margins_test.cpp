// Stability margins of the linearised loop against closed forms: a proportional and an
// integral loop on the stage, whose crossings, peak sensitivity and bandwidth follow from
// polynomials in w = omega^2; the hysteresis slope of each branch; the margin constraints.

#include <cmath>

#include <gtest/gtest.h>

#include "pzt/core/simulation.hpp"
#include "pzt/io/signal_spec.hpp"
#include "pzt/tune/loop_margins.hpp"
#include "pzt/tune/pid_problem.hpp"
#include "tune_test_util.hpp"

namespace pzt::tune {
namespace {

LoopSpec<double> PidOnly(double kp, double ki, double kd) {
  LoopSpec<double> spec;
  spec.controller.mode = LoopMode::kPid;
  spec.gains = {kp, ki, kd};
  spec.reference = ParseSignalSpec("step:amplitude=80");
  return PrepareLoopSpec(spec);
}

// L = kappa K k / (m s^2 + b s + k) with kappa = 1 - slope / d: the P loop in closed form.
struct ProportionalTruth {
  double crossover, phase_margin_deg, ms, bandwidth;
};

ProportionalTruth Proportional(const StageParams& p, double kappa, double gain) {
  const double m = p.m_kg, b = p.b_Ns_per_m, k = p.k_N_per_m, kk = k * (1 + kappa * gain);
  const double loop_dc = kappa * gain * k;
  ProportionalTruth t;
  // |L| = 1: m^2 w^2 + (b^2 - 2 k m) w + k^2 - loop_dc^2 = 0.
  const double qb = b * b - 2 * k * m, qc = k * k - loop_dc * loop_dc;
  const double w = (-qb + std::sqrt(qb * qb - 4 * m * m * qc)) / (2 * m * m);
  t.crossover = std::sqrt(w);
  t.phase_margin_deg = 180.0 - std::atan2(b * t.crossover, k - m * w) * 180.0 / M_PI;
  // |S|^2 = N / D, N = a w^2 + p w + c, D = a w^2 + q w + r; its stationary point solves
  // a (q - p) w^2 + 2 a (r - c) w + (p r - c q) = 0.
  const double a = m * m, pn = b * b - 2 * k * m, c = k * k, q = b * b - 2 * kk * m, r = kk * kk;
  const double A = a * (q - pn), B = 2 * a * (r - c), C = pn * r - c * q;
  const double ws = (-B - std::sqrt(B * B - 4 * A * C)) / (2 * A);
  const double ws2 = (-B + std::sqrt(B * B - 4 * A * C)) / (2 * A);
  t.ms = 1.0;
  for (double x : {ws, ws2})
    if (x > 0) t.ms = std::max(t.ms, std::sqrt((a * x * x + pn * x + c) / (a * x * x + q * x + r)));
  // |T|^2 = loop_dc^2 / D = |T(0)|^2 / 2  <=>  D = 2 r.
  t.bandwidth = std::sqrt((-q + std::sqrt(q * q + 4 * a * r)) / (2 * a));
  return t;
}

TEST(tune_Margins, ProportionalLoopMatchesClosedForms) {
  const StageParams p;
  for (const double kp : {5.0, 40.0, 250.0}) {
    for (const double slope_fraction : {0.0, 0.38}) {
      const double kappa = 1.0 - slope_fraction;
      const LoopMargins m =
          ComputeMargins(LineariseLoop(PidOnly(kp, 0, 0), slope_fraction * p.d_m_per_V, 0.0));
      const ProportionalTruth t = Proportional(p, kappa, kp);
      EXPECT_TRUE(m.closed_loop_stable);
      EXPECT_FALSE(std::isfinite(m.gain_margin)) << "second order: the phase never reaches -180";
      EXPECT_NEAR(m.gain_crossover_rad_per_s, t.crossover, 1e-6 * t.crossover) << kp;
      EXPECT_NEAR(m.phase_margin_deg, t.phase_margin_deg, 1e-6) << kp;
      EXPECT_NEAR(m.sensitivity_peak, t.ms, 1e-6 * t.ms) << kp;
      EXPECT_NEAR(m.bandwidth_rad_per_s, t.bandwidth, 1e-6 * t.bandwidth) << kp;
    }
  }
}

TEST(tune_Margins, IntegralLoopGainMarginIsBOverKappaKiM) {
  // L = kappa k Ki / (s (m s^2 + b s + k)) reaches -180 deg at w^2 = k / m, where
  // L = -kappa Ki m / b.
  const StageParams p;
  for (const double ki : {50.0, 300.0, 5000.0}) {
    const LoopMargins m = ComputeMargins(LineariseLoop(PidOnly(0, ki, 0), 0.0, 0.0));
    EXPECT_NEAR(m.phase_crossover_rad_per_s, std::sqrt(p.k_N_per_m / p.m_kg), 1e-6 * 371.8);
    const double gm = p.b_Ns_per_m / (ki * p.m_kg);
    EXPECT_NEAR(m.gain_margin, gm, 1e-6 * gm);
    EXPECT_EQ(m.closed_loop_stable, gm > 1.0) << ki;
  }
}

TEST(tune_Margins, BranchesUseTheHysteresisSlopeAtTheOperatingPoint) {
  // At the saturation value h = alpha d / (beta + gamma) the rising slope is 0 (kappa = 1),
  // the falling one alpha d (1 + (beta - gamma) / (beta + gamma)).
  const StageParams p;
  const double h_sat = HysteresisSaturation_m(p);
  const double kp = 40.0;
  std::vector<LoopMargins> branches;
  const LoopMargins worst = MarginsAt(PidOnly(kp, 0, 0), {h_sat, 0.0, 80.0}, &branches);
  ASSERT_EQ(branches.size(), 2u);
  const double falling_kappa =
      1.0 - p.alpha * (1.0 + (p.beta_per_V - p.gamma_per_V) / (p.beta_per_V + p.gamma_per_V));
  EXPECT_NEAR(branches[0].plant_slope, 0.0, 1e-20);
  EXPECT_NEAR(branches[0].phase_margin_deg, Proportional(p, 1.0, kp).phase_margin_deg, 1e-6);
  EXPECT_NEAR(branches[1].phase_margin_deg, Proportional(p, falling_kappa, kp).phase_margin_deg,
              1e-6);
  // More loop gain on the rising branch: the smaller phase margin and the larger Ms.
  EXPECT_EQ(worst.phase_margin_deg, branches[0].phase_margin_deg);
  EXPECT_EQ(worst.sensitivity_peak,
            std::max(branches[0].sensitivity_peak, branches[1].sensitivity_peak));
  EXPECT_EQ(worst.branch, "worst of rising and falling");
}

TEST(tune_Margins, ConstraintsAndPenaltiesFollowTheAnalysedMargins) {
  // The thesis loop at its ITSE+AE gains; a phase-margin limit above and below its margin.
  const std::vector<double> x = {62.61, 80.0102, 0.0301};
  PidObjectiveOptions free_options;
  const PidProblem free(LoopSpec<double>{}, free_options);
  const PidAnalysis a = free.Analyse({x[0], x[1], x[2]});
  ASSERT_TRUE(a.has_margins);
  const double pm = a.margins.phase_margin_deg, ms = a.margins.sensitivity_peak;
  ASSERT_GT(pm, 10.0);
  for (const double limit : {pm - 5.0, pm + 5.0}) {
    PidObjectiveOptions o;
    o.min_phase_margin_deg = limit;
    o.max_sensitivity = ms + 0.1;
    const PidProblem p(LoopSpec<double>{}, o);
    ASSERT_EQ(p.constraint_count(), 2);
    double g[2];
    EvaluationRequest constrained;
    constrained.constraints = g;
    const double raw = p.Evaluate(x, constrained);
    EXPECT_NEAR(raw, a.raw_cost, 1e-12 * raw);
    // The Jet run's steps differ a little, so its final state too: 1e-6.
    EXPECT_NEAR(g[0], limit - pm, 1e-6);
    EXPECT_NEAR(g[1], -0.1, 1e-6);
    const double penalised = p.Evaluate(x, {});
    const double expected = limit > pm ? raw * (1.0 + 100.0 * (limit - pm) / limit) : raw;
    EXPECT_NEAR(penalised, expected, 1e-9 * expected);
    // The penalised gradient (autodiff for the index, differences for the margin) against
    // central differences of the penalised value.
    double grad[3];
    EvaluationRequest with_gradient;
    with_gradient.gradient = grad;
    EXPECT_NEAR(p.Evaluate(x, with_gradient), penalised, 1e-6 * penalised);
    for (int i = 0; i < 3; ++i) {
      const double fd = testing::CentralDifference(p, x, i);
      EXPECT_NEAR(grad[i], fd, 2e-3 * std::abs(fd) + 1e-9) << "gain " << i << " limit " << limit;
    }
  }
}

}  // namespace
}  // namespace pzt::tune

// SampledPidProblem, the cost of the loop a target runs, against independent truth: closed-form
// indices of a loop that never moves, the continuous design it converges to as Ts shrinks,
// pzt's discrete law against a discrete PI written out by hand, and its penalties applied
// exactly as documented.

#include "pzt/tune/sampled_pid_problem.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "pzt/export/controller_export.hpp"
#include "pzt/export/discrete.hpp"
#include "pzt/export/targets.hpp"
#include "pzt/tune/pid_problem.hpp"

namespace pzt::tune {
namespace {

constexpr double kTs = 1e-4;

SampledObjectiveOptions Options(double t_end_s, SampledStart start = SampledStart::kFirstCommand) {
  SampledObjectiveOptions o;
  o.objective.scenarios[0].t_end_s = t_end_s;
  o.sample_time_s = kTs;
  o.initial_state = start;
  return o;
}

// pzt's discrete law (what json, yaml, matlab and c-header files run) for a controller.
SampledLawFactory PztFactory(const ControllerOptions& controller) {
  return [controller](const PidGains& g) {
    DiscretizationOptions d;
    d.sample_time_s = kTs;
    ExportSpec spec;
    spec.design = DesignDiscreteController(controller, g, StageParams{}, d);
    return DeployedLaw("pzt", spec, false);
  };
}

TEST(tune_SampledPidProblem, AStillLoopCostsTheClosedFormIndicesOfItsScenarios) {
  // A law that commands 0 V leaves the stage at rest: e = u_ref, so IAE = A T per scenario,
  // ITAE = A T^2 / 2, and the cost is their weighted sum, in the error unit asked for.
  SampledObjectiveOptions o = Options(0.05);
  o.objective.scenarios = {{"step:amplitude=80", 0.05, 1.0}, {"step:amplitude=20", 0.02, 3.0}};
  o.objective.error_unit = ErrorUnit::kMicrometre;
  const StageParams plant;
  const SampledPidProblem p(
      plant, plant.d_m_per_V,
      [](const PidGains&) -> SampledController {
        return [](double, double, double) { return 0.0; };
      },
      o);
  const double um_per_V = plant.d_m_per_V * 1e6;
  const double expected = um_per_V * (1.0 * 80 * 0.05 + 3.0 * 20 * 0.02);
  EXPECT_NEAR(p.Evaluate({1, 1, 0}, {}), expected, 1e-12 * expected);
  const SampledAnalysis a = p.Analyse({1, 1, 0});
  ASSERT_EQ(a.indices.size(), 2u);
  EXPECT_NEAR(a.indices[0][IndexKind::kITAE], um_per_V * 80 * 0.05 * 0.05 / 2, 1e-9);
  EXPECT_NEAR(a.indices[1][IndexKind::kISE], um_per_V * um_per_V * 20 * 20 * 0.02, 1e-9);
  EXPECT_FALSE(a.diverged);
  EXPECT_EQ(a.u_min_seen_V, 0.0);
  EXPECT_EQ(a.u_max_seen_V, 0.0);
}

TEST(tune_SampledPidProblem, PztsLawInPidModeIsTheDiscretePiWrittenOut) {
  // Mode pid, Kd = 0, Tustin integral: u_k = Kp e_k + I_k, I_k = I_(k-1) + Ki Ts (e_k +
  // e_(k-1)) / 2 from I_0 = 0, clamped to [-30, 150] V with conditional integration.
  ControllerOptions c;
  c.mode = LoopMode::kPid;
  c.u_min_V = -30;
  c.u_max_V = 150;
  const PidGains g{40.0, 120.0, 0.0};
  const StageParams plant;
  const SampledObjectiveOptions o = Options(0.05);
  const SampledPidProblem pzt(plant, plant.d_m_per_V, PztFactory(c), o);
  const SampledLawFactory by_hand = [&](const PidGains& gains) -> SampledController {
    auto state = std::make_shared<std::pair<double, double>>(0.0, std::nan(""));  // I, e_prev
    return [=](double, double u_ref, double y_m) {
      const double e = u_ref - y_m / plant.d_m_per_V;
      auto& [integral, e_prev] = *state;
      const double before = integral;
      if (!std::isnan(e_prev)) integral += gains.ki * kTs * (e + e_prev) / 2;
      e_prev = e;
      const double u_cmd = gains.kp * e + integral;
      const double u = std::clamp(u_cmd, -30.0, 150.0);
      if ((u_cmd > 150 && e > 0) || (u_cmd < -30 && e < 0)) integral = before;
      return u;
    };
  };
  const SampledPidProblem hand(plant, plant.d_m_per_V, by_hand, o);
  const double j_pzt = pzt.Evaluate({g.kp, g.ki, g.kd}, {});
  const double j_hand = hand.Evaluate({g.kp, g.ki, g.kd}, {});
  EXPECT_NEAR(j_pzt, j_hand, 1e-10 * j_hand);
  EXPECT_GT(pzt.Analyse(g).u_max_seen_V, 80.0);  // the loop moves: not a trivially equal pair
}

TEST(tune_SampledPidProblem, ConvergesToTheContinuousDesignAsTsShrinks) {
  // Hybrid PI with its observer: the sampled cost tends to the continuous loop's (an adaptive
  // integration of the continuous controller) at first order in Ts.
  const PidGains g{62.61, 80.0102, 0.0};
  PidObjectiveOptions objective;
  objective.scenarios[0].t_end_s = 0.05;
  const double continuous = PidProblem(LoopSpec<double>{}, objective).Evaluate({g.kp, g.ki, 0}, {});
  double previous = 1e9;
  for (double ts : {1e-4, 1e-5, 1e-6}) {
    SampledObjectiveOptions o = Options(0.05);
    o.sample_time_s = ts;
    const SampledLawFactory factory = [ts](const PidGains& gains) {
      DiscretizationOptions d;
      d.sample_time_s = ts;
      ExportSpec spec;
      spec.design = DesignDiscreteController({}, gains, StageParams{}, d);
      return DeployedLaw("pzt", spec, false);
    };
    const StageParams plant;
    const double sampled =
        SampledPidProblem(plant, plant.d_m_per_V, factory, o).Evaluate({g.kp, g.ki, 0}, {});
    const double rel = std::abs(sampled - continuous) / continuous;
    EXPECT_LT(rel, previous / 5) << ts;
    previous = rel;
  }
  EXPECT_LT(previous, 0.005);
}

TEST(tune_SampledPidProblem, StartingAtRestCostsTheHysteresisOfTheFirstStep) {
  // Open loop at 80 V held: from rest the hysteresis takes the 0 -> 80 V step (5.40 um,
  // docs/model.md), so the stage settles at d u - h instead of d u, and the error there is
  // h / d; from the first command it settles on the reference.
  const StageParams plant;
  const SampledLawFactory hold = [](const PidGains&) -> SampledController {
    return [](double, double u_ref, double) { return u_ref; };
  };
  const SampledPidProblem first(plant, plant.d_m_per_V, hold, Options(0.5));
  const SampledPidProblem rest(plant, plant.d_m_per_V, hold,
                               Options(0.5, SampledStart::kRestAtZero));
  const double h_V = 5.40e-6 / plant.d_m_per_V;
  const double j_first = first.Evaluate({0, 0, 0}, {}), j_rest = rest.Evaluate({0, 0, 0}, {});
  // Both settle within ~10 ms; the rest of the horizon adds |e| = h / d.
  EXPECT_NEAR((j_rest - j_first) / 0.5, h_V, 0.03 * h_V);
}

TEST(tune_SampledPidProblem, DivergenceCostsAFinitePenalty) {
  const StageParams plant;
  // Positive feedback: u = u_ref - 5000 e.
  const SampledLawFactory unstable = [](const PidGains&) -> SampledController {
    return [](double, double u_ref, double y_m) {
      return u_ref - 5000.0 * (u_ref - y_m / StageParams{}.d_m_per_V);
    };
  };
  const SampledPidProblem p(plant, plant.d_m_per_V, unstable, Options(0.1));
  const double cost = p.Evaluate({0, 0, 0}, {});
  EXPECT_TRUE(std::isfinite(cost));
  EXPECT_GE(cost, kDivergedCost);
  EXPECT_LE(cost, 2 * kDivergedCost);
  EXPECT_TRUE(p.Analyse({0, 0, 0}).diverged);
}

TEST(tune_SampledPidProblem, RingingAndOvershootPenaltiesAreTheDocumentedFactors) {
  // Thesis gains with their derivative at Ts: the applied voltage rings after arrival.
  const PidGains g{62.61, 80.0102, 0.0301};
  SampledObjectiveOptions o = Options(0.05);
  const StageParams plant;
  const SampledAnalysis free =
      SampledPidProblem(plant, plant.d_m_per_V, PztFactory({}), o).Analyse(g);
  ASSERT_GT(free.ringing.du_rms_V_per_s, 0.0);
  EXPECT_EQ(free.cost, free.raw_cost);
  o.max_du_rms_V_per_s = free.ringing.du_rms_V_per_s / 2;  // twice the limit: excess 1
  o.ringing_penalty = 3.0;
  const SampledAnalysis limited =
      SampledPidProblem(plant, plant.d_m_per_V, PztFactory({}), o).Analyse(g);
  EXPECT_NEAR(limited.cost, free.raw_cost * (1 + 3.0 * 1.0), 1e-9 * limited.cost);
  ASSERT_TRUE(std::isfinite(free.overshoot_pct));
  SampledObjectiveOptions os = Options(0.05);
  ASSERT_GT(free.overshoot_pct, 0.0);
  os.objective.max_overshoot_pct = free.overshoot_pct / 2;
  os.objective.overshoot_penalty_per_pct = 0.5;
  const SampledAnalysis over =
      SampledPidProblem(plant, plant.d_m_per_V, PztFactory({}), os).Analyse(g);
  EXPECT_NEAR(over.cost, free.raw_cost * (1 + 0.5 * free.overshoot_pct / 2), 1e-9 * over.cost);
}

// Analyse keeps no trace: what it measures sample by sample (the range of u, the overshoot, the
// ringing from the arrival and the late chatter, the final state) is what the functions of the
// trace give, to the bit: on pzt's law, which rings after it arrives, and on one that never
// reaches the 2 % band.
TEST(tune_SampledPidProblem, AnalyseWithoutATraceMeasuresWhatTheTraceShows) {
  const StageParams plant;
  const SampledObjectiveOptions o = Options(0.05);
  const SampledPidProblem ringing_law(plant, plant.d_m_per_V, PztFactory({}), o);
  const SampledPidProblem half_way(
      plant, plant.d_m_per_V,
      [](const PidGains&) -> SampledController {
        return [](double, double, double) { return 40.0; };
      },
      o);
  const PidGains g{62.61, 80.0102, 0.0301};
  for (const SampledPidProblem* p : {&ringing_law, &half_way}) {
    const SampledAnalysis a = p->Analyse(g);
    const Trace trace = p->Run(g, 0).trace;
    const double target_m = plant.d_m_per_V * 80.0;
    const double arrival = ArrivalTime(trace.t_s, trace.x_m, target_m);
    const Ringing ringing = MeasureRinging(trace.t_s, trace.u_V, arrival);
    // Analyse keeps the ringing of the scenario with the largest du_rms, above zero.
    const Ringing expected = ringing.du_rms_V_per_s > 0 ? ringing : Ringing{};
    EXPECT_EQ(a.ringing.from_s, expected.from_s);
    EXPECT_EQ(a.ringing.total_variation_V, expected.total_variation_V);
    EXPECT_EQ(a.ringing.du_rms_V_per_s, expected.du_rms_V_per_s);
    EXPECT_EQ(a.ringing.peak_to_peak_V, expected.peak_to_peak_V);
    EXPECT_EQ(a.ringing.frequency_Hz, expected.frequency_Hz);
    EXPECT_EQ(a.chatter_V, LateChatter_V(trace, target_m, 0.05));
    const double peak = *std::max_element(trace.x_m.begin(), trace.x_m.end());
    EXPECT_EQ(a.overshoot_pct, 100.0 * (peak - target_m) / target_m);
    EXPECT_EQ(a.u_min_seen_V, *std::min_element(trace.u_V.begin(), trace.u_V.end()));
    EXPECT_EQ(a.u_max_seen_V, *std::max_element(trace.u_V.begin(), trace.u_V.end()));
    EXPECT_EQ(a.final_state.h_m, trace.h_m.back());
    EXPECT_EQ(a.final_state.u_V, trace.u_V.back());
    int entries = 0;  // into the band, counted on the trace
    for (size_t k = 0; k < trace.x_m.size(); ++k) {
      const bool in = std::abs(trace.x_m[k] - target_m) <= 0.02 * target_m;
      const bool was = k > 0 && std::abs(trace.x_m[k - 1] - target_m) <= 0.02 * target_m;
      entries += in && !was;
    }
    if (p == &half_way) {
      EXPECT_EQ(entries, 0);  // never arrives: the last sample's time, and no ringing
      EXPECT_EQ(arrival, trace.t_s.back());
      EXPECT_EQ(a.ringing.peak_to_peak_V, 0.0);
    } else {
      EXPECT_GT(a.ringing.du_rms_V_per_s, 0.0);
      EXPECT_GT(a.chatter_V, 0.0);
    }
    if (p == &ringing_law) EXPECT_GE(entries, 1);  // arrives once, the windows restarted until then
  }
}

}  // namespace
}  // namespace pzt::tune

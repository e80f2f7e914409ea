#include "pzt/core/hysteresis.hpp"

#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "pzt/core/hysteresis_update.hpp"
#include "pzt/core/signals.hpp"
#include "test_util.hpp"

namespace pzt {
namespace {

using testing::RelativelyNear;

// dh/du = slope(h) integrated by plain RK4 in u over du, in n sub-steps.
template <class Slope>
double FineRk4(const Slope& f, double h, double du, int n) {
  const double step = du / n;
  for (int i = 0; i < n; ++i) {
    const double k1 = f(h), k2 = f(h + 0.5 * step * k1), k3 = f(h + 0.5 * step * k2),
                 k4 = f(h + step * k3);
    h += step / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return h;
}

// Independent truth: dh/du = alpha d - beta sgn(du) h - gamma |h| integrated by plain RK4 in u
// with a million sub-steps.
double FineIntegration(const StageParams& p, double h, double du) {
  const double s = du > 0 ? 1.0 : -1.0;
  auto f = [&](double hv) {
    return p.alpha * p.d_m_per_V - p.beta_per_V * s * hv - p.gamma_per_V * std::abs(hv);
  };
  return FineRk4(f, h, du, 1000000);
}

struct Segment {
  double h0_um, du_V;
};
void PrintTo(const Segment& s, std::ostream* os) {
  *os << "h0 " << s.h0_um << " um, du " << s.du_V << " V";
}

class core_MonotoneSegment : public ::testing::TestWithParam<Segment> {};

TEST_P(core_MonotoneSegment, ExactUpdateMatchesFineIntegration) {
  const StageParams p;
  const auto c = HysteresisCoefficients<double>::FromStage(p);
  const double h0 = GetParam().h0_um * 1e-6;
  const double exact = AdvanceHysteresis(c, h0, GetParam().du_V);
  const double fine = FineIntegration(p, h0, GetParam().du_V);
  EXPECT_NEAR(exact, fine, 1e-15 + 1e-10 * std::abs(fine))
      << "h0 " << h0 << " du " << GetParam().du_V;
  const HysteresisFromAnchor<double> from_anchor(c, h0);
  EXPECT_NEAR(from_anchor(GetParam().du_V), fine, 1e-15 + 1e-10 * std::abs(fine));
}

// Rising and falling, from both signs of h, including runs through h = 0 and into saturation.
INSTANTIATE_TEST_SUITE_P(Segments, core_MonotoneSegment,
                         ::testing::Values(Segment{0, 80}, Segment{0, -80}, Segment{2, 30},
                                           Segment{-2, 30}, Segment{-4, 200}, Segment{4, -200},
                                           Segment{3, -5}, Segment{-1, 0.5}, Segment{1.5, 1e-4},
                                           Segment{0, 5000}));

// Increments just short of and just past the one that takes h to zero against the motion, from
// both signs: the update decides cheaply whether the zero can be reached, and must not miss it.
TEST(core_Hysteresis, IncrementsAroundTheZeroCrossingMatchFineIntegration) {
  const StageParams p;
  const auto c = HysteresisCoefficients<double>::FromStage(p);
  for (double h0 : {-2e-6, 3e-6}) {
    const double s = h0 < 0 ? 1.0 : -1.0;  // the motion that drives h towards zero
    const double rate = s * p.beta_per_V - s * p.gamma_per_V;
    const double du_zero = std::log1p(-rate * h0 / c.gain_m_per_V) / rate;  // signed, along s
    for (double fraction : {0.5, 0.999, 1.001, 2.0}) {
      const double du = fraction * du_zero;
      const double fine = FineIntegration(p, h0, du);
      EXPECT_NEAR(AdvanceHysteresis(c, h0, du), fine, 1e-15 + 1e-10 * std::abs(fine))
          << "h0 " << h0 << " du " << du;
      EXPECT_EQ(AdvanceHysteresis(c, h0, du) < 0, h0 < 0 ? fraction < 1 : fraction > 1);
    }
  }
}

// The stages of a step evaluate one anchor in both directions, through h = 0 and not.
TEST(core_Hysteresis, OneAnchorServesIncrementsInBothDirections) {
  const StageParams p;
  const auto c = HysteresisCoefficients<double>::FromStage(p);
  const double h0 = 2e-6;
  const HysteresisFromAnchor<double> from_anchor(c, h0);
  for (double du : {-40.0, 3.0, -1.0, 30.0, -3.0, 1e-9, -1e-9, 0.0}) {
    const double fine = du == 0.0 ? h0 : FineIntegration(p, h0, du);
    EXPECT_NEAR(from_anchor(du), fine, 1e-15 + 1e-10 * std::abs(fine)) << "du " << du;
  }
}

TEST(core_Hysteresis, SaturatesAtAlphaDOverBetaPlusGamma) {
  const StageParams p;
  const auto c = HysteresisCoefficients<double>::FromStage(p);
  const double h_sat = p.alpha * p.d_m_per_V / (p.beta_per_V + p.gamma_per_V);
  EXPECT_TRUE(RelativelyNear(AdvanceHysteresis(c, 0.0, 5000.0), h_sat, 1e-12));
  EXPECT_TRUE(RelativelyNear(AdvanceHysteresis(c, 0.0, -5000.0), -h_sat, 1e-12));
  EXPECT_TRUE(RelativelyNear(HysteresisSaturation_m(p), h_sat, 1e-15));
  // docs/model.md#h-is-a-function-of-the-input-path-not-of-time: an exact 0 -> 80 V jump from h = 0
  // gives +5.40 um.
  EXPECT_NEAR(AdvanceHysteresis(c, 0.0, 80.0) * 1e6, 5.40, 0.005);
}

TEST(core_Hysteresis, ConsecutiveIncrementsCompose) {
  const auto c = HysteresisCoefficients<double>::FromStage(StageParams{});
  for (double h0 : {-3e-6, 0.0, 2e-6}) {
    for (double s : {1.0, -1.0}) {
      const double once = AdvanceHysteresis(c, h0, s * 50.0);
      const double twice = AdvanceHysteresis(c, AdvanceHysteresis(c, h0, s * 20.0), s * 30.0);
      EXPECT_NEAR(once, twice, 1e-18);
    }
  }
}

TEST(core_Hysteresis, GeneralExponentPathAgreesWithExactForNEqualOne) {
  // The general path integrates in u by RK4; the kink of |h| at h = 0 limits it to ~1e-6
  // relative when a segment crosses zero, 1e-8 otherwise.
  auto c = HysteresisCoefficients<double>::FromStage(StageParams{});
  for (double du : {80.0, -0.5}) {
    const double exact = AdvanceHysteresis(c, 1e-6, du);
    EXPECT_NEAR(detail::AdvanceGeneralExponent(c, 1e-6, du), exact, 1e-8 * std::abs(exact)) << du;
  }
  const double crossing = AdvanceHysteresis(c, 1e-6, -40.0);
  EXPECT_NEAR(detail::AdvanceGeneralExponent(c, 1e-6, -40.0), crossing, 2e-6 * std::abs(crossing));
}

// A fitted exponent far from 1 comes with beta and gamma scaled for it (~1e7 here, so that h
// still saturates at a few um): the update's sub-increments follow h's own voltage scale, and
// it agrees with a fine RK4 integration in u.
TEST(core_Hysteresis, GeneralExponentWithItsOwnShapeScaleIsExact) {
  StageParams p;
  p.n = 2.5;
  const double gain = p.alpha * p.d_m_per_V, h_sat_target = 4e-6;
  p.beta_per_V = 0.6 * gain / std::pow(h_sat_target, p.n);
  p.gamma_per_V = 0.4 * gain / std::pow(h_sat_target, p.n);
  const auto c = HysteresisCoefficients<double>::FromStage(p);
  EXPECT_TRUE(RelativelyNear(AdvanceHysteresis(c, 0.0, 400.0), h_sat_target, 1e-6));
  for (double du : {3.0, -7.0}) {
    const double s = du > 0 ? 1.0 : -1.0;
    auto f = [&](double hv) {
      const double sigma = hv > 0 ? 1.0 : -1.0;
      return gain - (p.beta_per_V * s * sigma + p.gamma_per_V) * std::pow(std::abs(hv), p.n);
    };
    const double h = FineRk4(f, 1e-6, du, 200000);
    EXPECT_NEAR(AdvanceHysteresis(c, 1e-6, du), h, 1e-6 * h_sat_target) << du;
  }
}

TEST(core_Hysteresis, GeneralExponentSaturatesWhereTheSlopeVanishes) {
  StageParams p;
  p.n = 2.0;
  const auto c = HysteresisCoefficients<double>::FromStage(p);
  // dh/du = alpha d - (beta + gamma) h^2 = 0 for rising u and h > 0.
  const double h_sat = std::sqrt(p.alpha * p.d_m_per_V / (p.beta_per_V + p.gamma_per_V));
  EXPECT_TRUE(RelativelyNear(AdvanceHysteresis(c, 0.0, 1e6), h_sat, 1e-6));
}

TEST(core_Hysteresis, IsRateIndependentInTheStageLoop) {
  // The same 0 -> 80 -> 0 V loop at 1 Hz and 10 Hz: h against u is identical when sampled at
  // the same phases.
  Trace slow, fast;
  SimulateTrace(
      testing::ThesisLoop(LoopMode::kOpenLoop, std::make_shared<TriangleSignal>(80.0, 1.0)),
      testing::TraceEvery(1.0 / 1000, 1.0), &slow);
  SimulateTrace(
      testing::ThesisLoop(LoopMode::kOpenLoop, std::make_shared<TriangleSignal>(80.0, 10.0)),
      testing::TraceEvery(0.1 / 1000, 0.1), &fast);
  ASSERT_EQ(slow.size(), fast.size());
  double max_diff = 0.0;
  for (size_t i = 0; i < slow.size(); ++i) {
    ASSERT_NEAR(slow.u_ref_V[i], fast.u_ref_V[i], 1e-9);
    max_diff = std::max(max_diff, std::abs(slow.h_m[i] - fast.h_m[i]));
  }
  EXPECT_LT(max_diff, 1e-15);
  // And the loop is open: h differs between the rising and the falling branch at 40 V.
  EXPECT_GT(std::abs(slow.h_m[250] - slow.h_m[750]), 1e-6);
}

// The sampled loops' specialised update is AdvanceHysteresis<double>, bit for bit: on both
// sides of h = 0, through the zero crossing, on the series branch (|rate du| < 1e-3) and the
// expm1 one, for beta > gamma, beta < gamma and gamma < 0 (where rate h / gain >= 1 is
// reachable), and through the general-exponent fallback.
TEST(core_HysteresisUpdate, AgreesWithAdvanceHysteresisToTheBit) {
  StageParams thesis;
  StageParams gamma_first = thesis, negative_gamma = thesis, general = thesis;
  gamma_first.gamma_per_V = 3 * thesis.beta_per_V;
  negative_gamma.gamma_per_V = -0.8 * thesis.beta_per_V;
  general.n = 1.5;
  std::mt19937_64 rng(7);
  long crossings = 0;
  for (const StageParams& p : {thesis, gamma_first, negative_gamma, general}) {
    const auto c = HysteresisCoefficients<double>::FromStage(p);
    const HysteresisUpdate update(c);
    const double h_sat = c.gain_m_per_V / (std::abs(c.beta_per_V) + std::abs(c.gamma_per_V));
    std::uniform_real_distribution<double> h_of(-1.5 * h_sat, 1.5 * h_sat), exponent(-8.0, 2.5),
        sign(-1.0, 1.0);
    for (int i = 0; i < 20000; ++i) {
      const double h = i % 50 == 0 ? 0.0 : h_of(rng);
      const double du = i % 97 == 0 ? 0.0 : std::copysign(std::pow(10.0, exponent(rng)), sign(rng));
      const double expected = AdvanceHysteresis(c, h, du), got = update(h, du);
      ASSERT_EQ(std::memcmp(&expected, &got, sizeof got), 0)
          << "h " << h << " du " << du << ": " << expected << " vs " << got;
      crossings += h != 0 && (expected > 0) != (h > 0);
    }
  }
  EXPECT_GT(crossings, 1000);  // the zero crossing was exercised
}

}  // namespace
}  // namespace pzt

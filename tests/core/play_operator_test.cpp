// The Prandtl-Ishlinskii operator and its inverse (play_operator.hpp), and the hysteresis seam
// of the loops (stage_hysteresis.hpp) over every family: against the operator's definition,
// a hand-computed inverse, P^-1[P[u]] = u on random inputs, and the continuous loop against the
// sampled-data loop on each family's plant.

#include "pzt/core/play_operator.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/core/sampled_data.hpp"
#include "pzt/core/simulation.hpp"
#include "pzt/core/stage_hysteresis.hpp"
#include "test_util.hpp"

namespace pzt {
namespace {

// identify's PI example: 15 plays, thresholds j 40 V / 15, weights falling with the threshold.
std::shared_ptr<PlayOperator> ExampleOperator(double w0_scale = 1.0) {
  auto op = std::make_shared<PlayOperator>();
  for (int j = 0; j < 15; ++j) {
    op->thresholds.push_back(40.0 * j / 15);
    op->weights.push_back(2.1e-7 * std::pow(0.8, j) * (j == 0 ? w0_scale : 1.0));
  }
  op->weights[13] = 0.0;  // a zero weight, as non-negative least squares gives
  return op;
}

StageParams StageOf(HysteresisFamily family) {
  StageParams p;
  if (family == HysteresisFamily::kPrandtlIshlinskii) {
    p.play = ExampleOperator();
    p.d_m_per_V = p.play->TotalWeight() * 0.6;
  }
  return p;
}

// The play operator from its definition, sample by sample (exact for an input monotone
// between samples).
std::vector<double> ApplyByDefinition(const PlayOperator& op, const std::vector<double>& u) {
  std::vector<double> state(op.weights.size(), 0.0), out;
  for (double v : u) {
    double sum = 0.0;
    for (size_t j = 0; j < state.size(); ++j) {
      state[j] = std::max(v - op.thresholds[j], std::min(v + op.thresholds[j], state[j]));
      sum += op.weights[j] * state[j];
    }
    out.push_back(sum);
  }
  return out;
}

// A random walk with reversals of every size, nested loops included.
std::vector<double> RandomInput(unsigned seed, size_t n, double scale) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> step(0.0, scale);
  std::vector<double> u(n);
  double v = 0.0;
  for (double& x : u) x = v += step(rng);
  return u;
}

TEST(PlayOperator, PathAgreesWithTheDefinition) {
  const auto op = ExampleOperator();
  const std::vector<double> u = RandomInput(3, 2000, 8.0);
  const std::vector<double> expected = ApplyByDefinition(*op, u);
  PlayPath<double> path(*op, 0.0);
  for (size_t i = 0; i < u.size(); ++i) {
    EXPECT_DOUBLE_EQ(path.Output(u[i]), expected[i]) << i;  // before the move: the same value
    path.MoveTo(u[i]);
    ASSERT_DOUBLE_EQ(path.anchor_output(), expected[i]) << i;
  }
}

TEST(PlayOperator, InverseOfTwoPlaysByHand) {
  // P = F_0 + F_1: loading curve phi(r) = r below 1, 2 r - 1 above; its inverse v below 1,
  // (v + 1) / 2 above, i.e. thresholds (0, phi(1) = 1) and weights (1, -1 / (2 * 1)).
  const PlayOperator p{{0.0, 1.0}, {1.0, 1.0}};
  const PlayOperator q = p.Inverse();
  EXPECT_EQ(q.thresholds, (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(q.weights, (std::vector<double>{1.0, -0.5}));
  // On loading to 3: P = 3 + 2 = 5 and Q(5) = 5 - 0.5 * 4 = 3.
  PlayPath<double> forward(p, 3.0), back(q, 5.0);
  EXPECT_DOUBLE_EQ(forward.anchor_output(), 5.0);
  EXPECT_DOUBLE_EQ(back.anchor_output(), 3.0);
}

TEST(PlayOperator, InverseUndoesTheOperatorOnRandomInputs) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    const auto op = ExampleOperator();
    const PlayOperator inverse = op->Inverse();
    const std::vector<double> u = RandomInput(seed, 5000, 5.0);
    const std::vector<double> v = ApplyByDefinition(*op, u);
    const std::vector<double> back = ApplyByDefinition(inverse, v);
    const std::vector<double> forward_again = ApplyByDefinition(*op, back);
    double worst = 0.0, worst_v = 0.0, scale = 0.0;
    for (size_t i = 0; i < u.size(); ++i) {
      worst = std::max(worst, std::abs(back[i] - u[i]));
      worst_v = std::max(worst_v, std::abs(forward_again[i] - v[i]));
      scale = std::max(scale, std::abs(u[i]));
    }
    EXPECT_LT(worst, 1e-12 * scale) << "seed " << seed;  // to rounding
    EXPECT_LT(worst_v, 1e-12 * scale * op->TotalWeight()) << "seed " << seed;
  }
}

TEST(PlayOperator, RefusesWhatHasNoInverse) {
  const auto flat = ExampleOperator(0.0);  // w0 = 0: flat after every reversal
  EXPECT_FALSE(flat->Invertible());
  EXPECT_THROW(flat->Inverse(), InvalidArgument);
  const PlayOperator unordered{{0.0, 2.0, 1.0}, {1.0, 1.0, 1.0}};
  EXPECT_THROW(unordered.Validate(), InvalidArgument);
  StageParams model = StageOf(HysteresisFamily::kPrandtlIshlinskii);
  model.play = flat;
  ControllerOptions hybrid;
  EXPECT_THROW(CheckPlayModel(model, hybrid, nullptr), InvalidArgument);
  hybrid.mode = LoopMode::kPid;
  EXPECT_NO_THROW(CheckPlayModel(model, hybrid, nullptr));
}

// The battery over every family of the seam.
class EveryFamily : public ::testing::TestWithParam<NamedValue<HysteresisFamily>> {};

// Exact over monotone increments: one increment, or the same split at an anchor, agree.
TEST_P(EveryFamily, SplitIncrementAgrees) {
  const StageParams p = StageOf(GetParam().value);
  const auto c = HysteresisCoefficients<double>::FromStage(p);
  for (double du : {35.0, -50.0}) {
    StageHysteresisPath<double> whole(p, c, 10.0), split(p, c, 10.0);
    const double h_mid = split(10.0, 0.3 * du);
    split.Reanchor(c, 10.0, 0.3 * du, h_mid);
    EXPECT_TRUE(testing::RelativelyNear(split(10.0 + 0.3 * du, 0.7 * du), whole(10.0, du), 1e-12))
        << GetParam().name << " du " << du;
  }
}

// Open loop on a staircase: the continuous loop's plant and the sampled-data loop's (the
// voltage held between samples is the continuous input exactly) are the same trajectory.
TEST_P(EveryFamily, ContinuousAndSampledLoopsAgree) {
  LoopSpec<double> spec;
  spec.plant = spec.model = StageOf(GetParam().value);
  spec.controller.mode = LoopMode::kOpenLoop;
  spec.reference = std::make_shared<StepSignal>(-20.0, 0.01, 60.0);
  spec = PrepareLoopSpec(spec);
  SimulationOptions options = testing::TraceEvery(0.0, 0.02);
  options.integrator.method = IntegratorMethod::kDormandPrince45;
  options.integrator.relative_tolerance = options.integrator.absolute_tolerance = 1e-10;
  const SimulationResult continuous = SimulateTrace(spec, options, nullptr);
  const SampledDataResult sampled = SimulateSampledData(
      spec.plant, spec.model.d_m_per_V, spec.reference,
      [](double, double u_ref, double) { return u_ref; }, 1e-3, options,
      SampledStart::kFirstCommand);
  ASSERT_TRUE(continuous.ok());
  ASSERT_EQ(sampled.status, IntegrationStatus::kSuccess);
  EXPECT_TRUE(testing::RelativelyNear(sampled.indices.Get(IndexKind::kIAE),
                                      continuous.indices.Get(IndexKind::kIAE), 1e-6))
      << GetParam().name;
}

INSTANTIATE_TEST_SUITE_P(Hysteresis, EveryFamily, ::testing::ValuesIn(kHysteresisFamilyNames),
                         [](const auto& info) {
                           std::string name = info.param.name;
                           for (char& ch : name)
                             if (ch == '-') ch = '_';
                           return name;
                         });

// The hybrid loop's feedforward on its own model is the exact inverse: the plant's drive P[u]
// is d u_ref, so the displacement is the mechanics' lag of d u_ref and settles on it.
TEST(PlayFeedforward, CancelsTheOperatorOfItsModel) {
  LoopSpec<double> spec;
  spec.plant = spec.model = StageOf(HysteresisFamily::kPrandtlIshlinskii);
  spec.controller.mode = LoopMode::kFeedforward;
  spec.reference = std::make_shared<StepSignal>(-15.0, 0.05, 30.0);
  spec = PrepareLoopSpec(spec);
  // 0.45 s after the step: 30 time constants b / k of the thesis mechanics.
  SimulationOptions options = testing::TraceEvery(0.0, 0.5);
  options.integrator.method = IntegratorMethod::kDormandPrince45;
  const SimulationResult run = SimulateTrace(spec, options, nullptr);
  ASSERT_TRUE(run.ok());
  EXPECT_TRUE(testing::RelativelyNear(run.final_x_m, -15.0 * spec.model.d_m_per_V, 1e-6));
  // Open loop lands elsewhere: the operator's memory after the reversal.
  spec.controller.mode = LoopMode::kOpenLoop;
  const SimulationResult open = SimulateTrace(spec, options, nullptr);
  EXPECT_GT(std::abs(open.final_x_m / (-15.0 * spec.model.d_m_per_V) - 1.0), 0.05);
}

}  // namespace
}  // namespace pzt

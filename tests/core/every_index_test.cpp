// Every index of the table (indices.hpp) on every integration path: the stage loop's
// quadrature states under exponential collocation, Dormand-Prince, Rosenbrock and Runge-Kutta
// 4, the sampled-data loop's closed forms, and the trapezoidal rule of logs, against
// independent truth: the open-loop step's closed-form error (each index's definition written
// again below, not read from the table), and for a closed loop, whose error changes sign, the
// trapezoidal rule with Richardson extrapolation on a tolerance-1e-12 trace.

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pzt/core/indices.hpp"
#include "pzt/core/sampled_data.hpp"
#include "pzt/core/simulation.hpp"
#include "test_util.hpp"

namespace pzt {
namespace {

using testing::RelativelyNear;

// The test's own definition of each index: int t^time |e|^power dt, or a weighted sum. One
// row per row of kIndexSpecs (IndexTableHasATestRow checks).
struct TestRow {
  IndexKind kind;
  int time_power = 0, error_power = 0;                // integral indices
  std::vector<std::pair<IndexKind, double>> terms{};  // composites, at kWeights
};
const CompositeWeights kWeights{2.0, 3.0};
const std::vector<TestRow> kTestRows = {
    {IndexKind::kIAE, 0, 1},
    {IndexKind::kISE, 0, 2},
    {IndexKind::kITAE, 1, 1},
    {IndexKind::kITSE, 1, 2},
    {IndexKind::kITSEPlusAE, 0, 0, {{IndexKind::kITSE, 2.0}, {IndexKind::kIAE, 3.0}}},
    {IndexKind::kIT2AE, 2, 1},
};

const TestRow& RowOf(IndexKind kind) {
  for (const TestRow& row : kTestRows)
    if (row.kind == kind) return row;
  throw std::logic_error("no test row for " + IndexName(kind));
}

// The value of a row from the integral indices' truth, integral(time power, error power).
double Expected(const TestRow& row, const std::function<double(int, int)>& integral) {
  if (row.terms.empty()) return integral(row.time_power, row.error_power);
  double sum = 0.0;
  for (const auto& [kind, weight] : row.terms)
    sum += weight * integral(RowOf(kind).time_power, RowOf(kind).error_power);
  return sum;
}

TEST(core_EveryIndex, IndexTableHasATestRow) {
  for (const IndexSpec& spec : kIndexSpecs) {
    const TestRow& row = RowOf(spec.kind);
    if (row.terms.empty()) {
      EXPECT_EQ(spec.time_power, row.time_power) << spec.name;
      EXPECT_EQ(spec.error_power, row.error_power) << spec.name;
    } else {
      EXPECT_TRUE(spec.composite()) << spec.name;
    }
  }
  EXPECT_EQ(kTestRows.size(), static_cast<size_t>(kIndexCount));
}

// int_0^T t^k e^(lambda t) dt by I_k = T^k e^(lambda T) / lambda - k / lambda I_(k-1).
double ExponentialMoment(int k, double lambda, double t_end) {
  double moment = std::expm1(lambda * t_end) / lambda;
  for (int j = 1; j <= k; ++j)
    moment = std::pow(t_end, j) * std::exp(lambda * t_end) / lambda - j / lambda * moment;
  return moment;
}

// Open loop, a step to 80 V at t = 0: the hysteresis stays at h = 0 and the stage is linear
// and overdamped, so e(t) = 80 (l2 e^(l1 t) - l1 e^(l2 t)) / (l2 - l1) > 0.
constexpr double kStepV = 80.0, kHorizonS = 0.1;
struct OpenLoopTruth {
  double l1, l2;
  OpenLoopTruth() {
    const StageParams p;
    const double b = p.b_Ns_per_m / p.m_kg, k = p.k_N_per_m / p.m_kg;
    l1 = (-b + std::sqrt(b * b - 4 * k)) / 2;
    l2 = (-b - std::sqrt(b * b - 4 * k)) / 2;
  }
  double Error(double t) const {
    return kStepV * (l2 * std::exp(l1 * t) - l1 * std::exp(l2 * t)) / (l2 - l1);
  }
  double Integral(int time_power, int error_power) const {
    const double c = kStepV / (l2 - l1);
    if (error_power == 1)
      return c * (l2 * ExponentialMoment(time_power, l1, kHorizonS) -
                  l1 * ExponentialMoment(time_power, l2, kHorizonS));
    return c * c *
           (l2 * l2 * ExponentialMoment(time_power, 2 * l1, kHorizonS) -
            2 * l1 * l2 * ExponentialMoment(time_power, l1 + l2, kHorizonS) +
            l1 * l1 * ExponentialMoment(time_power, 2 * l2, kHorizonS));
  }
};

enum class Path {
  kExponentialCollocation,
  kDormandPrince45,
  kRosenbrock34,
  kRungeKutta4,
  kSampledData,
  kTrapezoid,
};

std::string PathName(Path path) {
  static const char* const kNames[] = {"ExponentialCollocation",
                                       "DormandPrince45",
                                       "Rosenbrock34",
                                       "RungeKutta4",
                                       "SampledData",
                                       "Trapezoid"};
  return kNames[static_cast<int>(path)];
}

bool IsStageLoopPath(Path path) { return path != Path::kSampledData && path != Path::kTrapezoid; }

SimulationOptions OptionsFor(Path path, double t_end_s) {
  SimulationOptions o;
  o.t_end_s = t_end_s;
  o.integrator.relative_tolerance = o.integrator.absolute_tolerance = 1e-9;
  o.integrator.fixed_step_s = 1e-6;
  switch (path) {
    case Path::kExponentialCollocation:
      o.integrator.method = IntegratorMethod::kExponentialCollocation;
      break;
    case Path::kRosenbrock34:
      o.integrator.method = IntegratorMethod::kRosenbrock34;
      break;
    case Path::kRungeKutta4:
      o.integrator.method = IntegratorMethod::kRungeKutta4;
      break;
    default:
      o.integrator.method = IntegratorMethod::kDormandPrince45;
  }
  return o;
}

// Indices by the trapezoidal rule on n + 1 samples of e, extrapolated from n / 2 (Richardson:
// the rule's error is a series in even powers of the spacing).
Indices Trapezoid(const std::function<double(double)>& e, double t_end_s, long n) {
  auto rule = [&](long intervals) {
    std::vector<double> t(intervals + 1), v(intervals + 1);
    for (long i = 0; i <= intervals; ++i) {
      t[i] = t_end_s * static_cast<double>(i) / static_cast<double>(intervals);
      v[i] = e(t[i]);
    }
    return IndicesFromSamples(t, v);
  };
  const Indices fine = rule(n), coarse = rule(n / 2);
  Indices out;
  for (int slot = 0; slot < kIntegralIndexCount; ++slot)
    out.integral[slot] = (4 * fine.integral[slot] - coarse.integral[slot]) / 3;
  return out;
}

class core_EveryIndexOnEveryIntegrator : public ::testing::TestWithParam<Path> {};

TEST_P(core_EveryIndexOnEveryIntegrator, OpenLoopStepMatchesTheClosedForm) {
  const Path path = GetParam();
  const OpenLoopTruth truth;
  const auto reference = std::make_shared<StepSignal>(kStepV);
  const auto spec = testing::ThesisLoop(LoopMode::kOpenLoop, reference);
  Indices indices;
  double tolerance = 1e-7;
  if (IsStageLoopPath(path)) {
    const SimulationResult r = SimulateLoop(spec, OptionsFor(path, kHorizonS));
    ASSERT_TRUE(r.ok());
    if (path == Path::kExponentialCollocation) {
      EXPECT_EQ(r.stats.method, IntegratorMethod::kExponentialCollocation);
    }
    indices = r.indices;
    if (path == Path::kRungeKutta4) tolerance = 1e-9;
  } else if (path == Path::kSampledData) {
    // The open-loop controller holds the reference, which is constant after t = 0: the
    // sampled-data loop's error is the continuous one.
    const auto r = SimulateSampledData(
        spec.plant, spec.model.d_m_per_V, reference,
        [](double, double u_ref_V, double) { return u_ref_V; }, 1e-4, OptionsFor(path, kHorizonS),
        SampledStart::kFirstCommand);
    ASSERT_EQ(r.status, IntegrationStatus::kSuccess);
    indices = r.indices;
    tolerance = 1e-9;
  } else {
    indices = Trapezoid([&](double t) { return truth.Error(t); }, kHorizonS, 200000);
    tolerance = 1e-8;
  }
  for (const IndexSpec& spec_row : kIndexSpecs) {
    const double expected = Expected(
        RowOf(spec_row.kind), [&](int time, int power) { return truth.Integral(time, power); });
    EXPECT_TRUE(RelativelyNear(indices.Get(spec_row.kind, kWeights), expected, tolerance))
        << spec_row.name << " on " << PathName(path);
  }
}

// The hybrid loop's step (the thesis' ITSE+AE gains), whose error changes sign: every stage
// loop path against the extrapolated trapezoidal rule on a tolerance-1e-12 Dormand-Prince
// trace (e sampled at 4e-8 s).
TEST_P(core_EveryIndexOnEveryIntegrator, ClosedLoopStepMatchesTheTraceOfATightRun) {
  const Path path = GetParam();
  if (!IsStageLoopPath(path)) GTEST_SKIP() << "the open-loop test covers this path";
  constexpr double kT = 0.01;
  const auto spec =
      testing::ThesisLoop(LoopMode::kHybrid, std::make_shared<StepSignal>(kStepV, 0.0));
  SimulationOptions tight = OptionsFor(Path::kDormandPrince45, kT);
  tight.integrator.relative_tolerance = tight.integrator.absolute_tolerance = 1e-12;
  tight.output.interval_s = kT / 250000;
  Trace trace;
  ASSERT_TRUE(SimulateTrace(spec, tight, &trace).ok());
  const Indices fine = IndicesFromSamples(trace.t_s, trace.e_V);
  std::vector<double> t_half, e_half;
  for (size_t i = 0; i < trace.size(); i += 2)
    t_half.push_back(trace.t_s[i]), e_half.push_back(trace.e_V[i]);
  const Indices coarse = IndicesFromSamples(t_half, e_half);
  const SimulationResult r = SimulateLoop(spec, OptionsFor(path, kT));
  ASSERT_TRUE(r.ok());
  if (path == Path::kExponentialCollocation) {
    EXPECT_EQ(r.stats.method, IntegratorMethod::kExponentialCollocation);
  }
  for (const IndexSpec& spec_row : kIndexSpecs) {
    const double expected = Expected(RowOf(spec_row.kind), [&](int time, int power) {
      for (int slot = 0; slot < kIntegralIndexCount; ++slot)
        if (IntegralSpec(slot).time_power == time && IntegralSpec(slot).error_power == power)
          return (4 * fine.integral[slot] - coarse.integral[slot]) / 3;
      ADD_FAILURE() << "no integral index t^" << time << " |e|^" << power;
      return 0.0;
    });
    EXPECT_TRUE(RelativelyNear(r.indices.Get(spec_row.kind, kWeights), expected, 2e-6))
        << spec_row.name << " on " << PathName(path);
  }
}

INSTANTIATE_TEST_SUITE_P(Paths, core_EveryIndexOnEveryIntegrator,
                         ::testing::Values(Path::kExponentialCollocation, Path::kDormandPrince45,
                                           Path::kRosenbrock34, Path::kRungeKutta4,
                                           Path::kSampledData, Path::kTrapezoid),
                         [](const auto& info) { return PathName(info.param); });

}  // namespace
}  // namespace pzt

// The Bouc-Wen oscillator through identify: parameters recovered from a log generated with
// known truth (the benchmark's multisine force, its true parameters, noise at the benchmark's
// level), from the default start; and the periodic validation of the shipped test set.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "pzt/identify/bouc_wen_oscillator_model.hpp"
#include "pzt/identify/identify.hpp"
#include "pzt/identify/model_cost.hpp"
#include "pzt/identify/periodic_validation.hpp"
#include "pzt/io/table.hpp"
#include "pzt/models/band_limited_input.hpp"
#include "pzt/models/bouc_wen_oscillator.hpp"

namespace pzt::identify {
namespace {

StageLog BenchmarkMultisine() {
  const std::string file = std::string(PZT_SOURCE_DIR) + "/datasets/boucwen/test_multisine.csv";
  const Table table = ReadTable(file);
  StageLog log;
  log.file = file;
  log.t_s = table.columns[FindColumn(table, "t_s")];
  log.u_V = table.columns[FindColumn(table, "u_N")];
  log.y_m = table.columns[FindColumn(table, "y_m")];
  log.line = table.line_of_row;
  return log;
}

TEST(identify_BoucWenModelTest, RecoversTheTruthFromTheDefaultStart) {
  StageLog log = BenchmarkMultisine();  // its force, from rest: a transient, then a period
  const OscillatorParams truth;
  const BandLimitedInput input(0.0, 1 / 750.0, log.u_V);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 8e-6);
  SimulateOscillator(truth, input, log.size(), OscillatorSimulationOptions{}, {},
                     [&](size_t i, double y, double, double) { log.y_m[i] = y + noise(rng); });
  IdentifyOptions options;
  options.initial_state = InitialStateChoice::kZeroHistory;
  const IdentifyResult r =
      Identify({log}, ParameterSpec(FindModel("bouc-wen-oscillator")), options);
  ASSERT_TRUE(r.converged) << r.termination;
  ASSERT_TRUE(r.uncertainty.available) << r.uncertainty.message;
  EXPECT_NEAR(r.logs.front().rmse_m, 8e-6, 0.3e-6);  // at the noise
  const std::vector<double> expected = {
      truth.m_kg,          truth.c_Ns_per_m,       truth.k_N_per_m,
      truth.alpha_N_per_m, truth.beta_gamma_per_m, truth.beta_delta_per_m};
  const auto& names = r.model->Parameters();
  for (size_t i = 0; i < expected.size(); ++i) {
    const auto at =
        std::find(r.uncertainty.names.begin(), r.uncertainty.names.end(), names[i].name);
    ASSERT_NE(at, r.uncertainty.names.end()) << names[i].name;
    const double sigma = r.uncertainty.std_error[at - r.uncertainty.names.begin()];
    EXPECT_LT(std::abs(r.values[i] - expected[i]), 4 * sigma) << names[i].name;
    EXPECT_LT(sigma, 0.05 * std::abs(expected[i])) << names[i].name;  // a real estimate
  }
}

// The cost's Jacobian (Jets over the parameters and, from rest, the initial states; offset,
// drift and delay in closed form) against central differences of its residuals.
TEST(identify_BoucWenModelTest, CostJacobianMatchesCentralDifferences) {
  StageLog log = BenchmarkMultisine();
  log.t_s.resize(1500);
  log.u_V.resize(1500);
  log.y_m.resize(1500);
  const SampledSignal input(log.t_s, log.u_V);
  const ModelPtr model = FindModel("bouc-wen-oscillator");
  const ModelOptions options;
  constexpr int kParams = BoucWenOscillatorModel::kParameters;
  constexpr int kNuisance = kNuisanceBase + BoucWenOscillatorModel::kStates;
  const OscillatorParams p;
  const double values[kParams] = {1.1 * p.m_kg,          p.c_Ns_per_m,       p.k_N_per_m,
                                  0.9 * p.alpha_N_per_m, p.beta_gamma_per_m, p.beta_delta_per_m};
  for (InitialStateKind kind : {InitialStateKind::kZeroHistory, InitialStateKind::kRest}) {
    const bool from_rest = kind == InitialStateKind::kRest;
    std::unique_ptr<ceres::CostFunction> cost(model->MakeCost(
        {&input, &log.y_m, SimulationInput{&input, kind, &options}, from_rest, 100}));
    std::array<double, kParams> theta;
    for (int i = 0; i < kParams; ++i) theta[i] = ToSolver(model->Parameters()[i], values[i]);
    // offset [um], drift [um/s], delay [ms], y0, v0, z0 in solver units (z0 [N] at rest)
    std::array<double, kNuisance> nuisance = {0.5, 3.0, from_rest ? 0.2 : 0.0, 0.0, 0.0, 2.0};
    const size_t n = log.size();
    auto evaluate = [&](bool jacobian, std::vector<double>* r, std::vector<double>* j0,
                        std::vector<double>* j1) {
      r->assign(n, 0.0);
      j0->assign(n * kParams, 0.0);
      j1->assign(n * kNuisance, 0.0);
      const double* parameters[] = {theta.data(), nuisance.data()};
      double* jacobians[] = {j0->data(), j1->data()};
      EXPECT_TRUE(cost->Evaluate(parameters, r->data(), jacobian ? jacobians : nullptr));
    };
    std::vector<double> r, j0, j1, r_plus, r_minus, unused0, unused1;
    evaluate(true, &r, &j0, &j1);
    for (size_t i = 0; i < 100; ++i) EXPECT_EQ(r[i], 0.0);  // skipped samples
    // tolerance: relative to the largest derivative. The parameters' columns come from Jets
    // that do not see the integrator's cuts at reversals move with the parameters (0.3 % on
    // this log, IntegrateOscillatorFixedStep); the nuisance columns are closed forms.
    auto check = [&](double* block, int size, int index, const std::vector<double>& jac,
                     const std::string& name, double tolerance) {
      const double h = 1e-6 * std::max(1.0, std::abs(block[index]));
      const double saved = block[index];
      block[index] = saved + h;
      evaluate(false, &r_plus, &unused0, &unused1);
      block[index] = saved - h;
      evaluate(false, &r_minus, &unused0, &unused1);
      block[index] = saved;
      double worst = 0, scale = 0;
      for (size_t i = 0; i < n; ++i) {
        const double fd = (r_plus[i] - r_minus[i]) / (2 * h);
        worst = std::max(worst, std::abs(fd - jac[i * size + index]));
        scale = std::max(scale, std::abs(fd));
      }
      EXPECT_GT(scale, 0.0) << name;
      EXPECT_LE(worst, tolerance * scale) << name << " " << InitialStateKindName(kind);
    };
    for (int i = 0; i < kParams; ++i)
      check(theta.data(), kParams, i, j0, model->Parameters()[i].name, 1e-2);
    check(nuisance.data(), kNuisance, kOffset, j1, "offset", 1e-6);
    check(nuisance.data(), kNuisance, kDrift, j1, "drift", 1e-6);
    if (from_rest) {
      check(nuisance.data(), kNuisance, kDelay, j1, "delay", 1e-2);
      check(nuisance.data(), kNuisance, kNuisanceBase + 2, j1, "z0", 1e-2);
    }
  }
}

TEST(identify_BoucWenModelTest, PeriodicValidationOfTheTestSetWithTheTrueParameters) {
  const StageLog log = BenchmarkMultisine();
  const OscillatorParams truth;
  const std::vector<double> values = {
      truth.m_kg,          truth.c_Ns_per_m,       truth.k_N_per_m,
      truth.alpha_N_per_m, truth.beta_gamma_per_m, truth.beta_delta_per_m};
  const ModelPtr model = FindModel("bouc-wen-oscillator");
  const PeriodicLogFit periodic = EvaluatePeriodicOnLog(*model, values, log, ModelOptions{});
  EXPECT_TRUE(periodic.converged);
  EXPECT_LT(periodic.fit.rmse_m, 2.6e-7);  // 2.4e-7 without the simulator's output filter
  // From rest the transient dominates.
  EXPECT_GT(EvaluateOnLog(*model, values, log, 0.0, InitialStateKind::kZeroHistory, {}).rmse_m,
            1e-5);
}

}  // namespace
}  // namespace pzt::identify

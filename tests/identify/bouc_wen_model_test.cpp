// The Bouc-Wen oscillator through identify: parameters recovered from a log generated with
// known truth (the benchmark's multisine force, its true parameters, noise at the benchmark's
// level, simulated by the oscillator's own integrator, not the fit's), from the default start;
// and the periodic validation of the shipped test set. The Jacobian, rest, refusal and
// self-generated recovery checks are the registry's battery's (model_battery_test.cpp).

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

// The Bouc-Wen oscillator on the Noel-Schoukens benchmark: the whole `pzt identify` fit of the
// dynoNet training realisation from the default start, and one cost evaluation of it with
// double (residuals) and with Jets (residuals and Jacobian). scripts/boucwen_benchmarks.sh runs
// them for docs/boucwen.md.

#include <cmath>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>
#include <ceres/jet.h>

#include "pzt/identify/bouc_wen_oscillator_model.hpp"
#include "pzt/identify/identify.hpp"
#include "pzt/identify/model_cost.hpp"
#include "pzt/models/bouc_wen_oscillator.hpp"

namespace {

using namespace pzt::identify;

const StageLog& TrainingLog() {
  static const StageLog log = [] {
    LogReadOptions read;
    read.time_column = "t_s";
    read.input_column = "u_N";
    read.output_column = "y_m";
    return ReadStageLog(std::string(PZT_SOURCE_DIR) + "/datasets/boucwen/train_dynonet.csv", read);
  }();
  return log;
}

constexpr size_t kTransientSamples = 8192;  // the first period, as in docs/boucwen.md

// `pzt identify train_dynonet.csv --model bouc-wen-oscillator --skip-samples 8192 --threads 1`.
void BM_OscillatorFit(benchmark::State& state) {
  const ParameterSpec spec(FindModel(pzt::kOscillatorModelTag));
  IdentifyOptions options;
  options.skip_samples = kTransientSamples;
  options.threads = 1;
  IdentifyResult r;
  for (auto _ : state) {
    r = Identify({TrainingLog()}, spec, options);
    benchmark::DoNotOptimize(r.values);
  }
  state.counters["lm_iterations"] = r.iterations;
  state.counters["train_rmse_nm"] = r.logs[0].rmse_m * 1e9;
}
BENCHMARK(BM_OscillatorFit)->Unit(benchmark::kSecond);

// One evaluation at the benchmark's true parameters, from zero history as the fit above.
void EvaluateCost(benchmark::State& state, bool jacobian) {
  const StageLog& log = TrainingLog();
  const pzt::SampledSignal input(log.t_s, log.u_V);
  const ModelPtr model = FindModel(pzt::kOscillatorModelTag);
  const ModelOptions options;
  std::unique_ptr<ceres::CostFunction> cost(model->MakeCost(
      {&input, &log.y_m, SimulationInput{&input, InitialStateKind::kZeroHistory, &options}, false,
       kTransientSamples}));
  constexpr int kParameters = BoucWenOscillatorModel::kParameters;
  constexpr int kNuisance = kNuisanceBase + BoucWenOscillatorModel::kStates;
  const pzt::OscillatorParams truth;
  const double values[kParameters] = {
      truth.m_kg,          truth.c_Ns_per_m,       truth.k_N_per_m,
      truth.alpha_N_per_m, truth.beta_gamma_per_m, truth.beta_delta_per_m};
  double physical[kParameters], nuisance[kNuisance] = {};
  for (int i = 0; i < kParameters; ++i) physical[i] = ToSolver(model->Parameters()[i], values[i]);
  const double* parameters[] = {physical, nuisance};
  std::vector<double> residuals(log.size()), j0(log.size() * kParameters),
      j1(log.size() * kNuisance);
  double* jacobians[] = {j0.data(), j1.data()};
  for (auto _ : state)
    benchmark::DoNotOptimize(
        cost->Evaluate(parameters, residuals.data(), jacobian ? jacobians : nullptr));
  state.SetItemsProcessed(state.iterations() * log.size());
}
void BM_OscillatorCostDouble(benchmark::State& state) { EvaluateCost(state, false); }
void BM_OscillatorCostJet(benchmark::State& state) { EvaluateCost(state, true); }
BENCHMARK(BM_OscillatorCostDouble)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OscillatorCostJet)->Unit(benchmark::kMillisecond);

// The simulation inside one Jacobian evaluation, with Jets of N slots (the first six seeded
// with the parameters). Args {substeps, tolerance exponent}: substeps > 0 is the fits' fixed-step
// Runge-Kutta 4 (IntegrateOscillatorFixedStep), 0 the adaptive Dormand-Prince at tolerance
// 10^-exponent. {0, 8} with N = 12 is what the fit used before: DP45 at 1e-8, Jets over both
// parameter blocks of the cost (parameters and nuisance).
template <int N>
void BM_OscillatorSimulateJet(benchmark::State& state) {
  using Jet = ceres::Jet<double, N>;
  const StageLog& log = TrainingLog();
  const pzt::BandLimitedInput input(log.t_s.front(), log.t_s[1] - log.t_s[0], log.u_V);
  pzt::OscillatorParameters<Jet> p = pzt::OscillatorParams{}.Cast<Jet>();
  Jet* slots[] = {&p.m_kg,          &p.c_Ns_per_m,       &p.k_N_per_m,
                  &p.alpha_N_per_m, &p.beta_gamma_per_m, &p.beta_delta_per_m};
  for (int i = 0; i < 6; ++i) slots[i]->v[i] = 1.0;
  pzt::OscillatorSimulationOptions options;
  options.fixed_substeps = static_cast<int>(state.range(0));
  options.integrator.relative_tolerance = options.integrator.absolute_tolerance =
      std::pow(10.0, -double(state.range(1)));
  pzt::IntegrationStats stats;
  for (auto _ : state) {
    double sum = 0.0;
    stats = pzt::SimulateOscillator(
        p, input, log.size(), options, {},
        [&](size_t, const Jet& y, const Jet&, const Jet&) { sum += y.a + y.v[0]; });
    benchmark::DoNotOptimize(sum);
  }
  state.counters["steps_per_sample"] = double(stats.steps) / double(log.size());
}
BENCHMARK_TEMPLATE(BM_OscillatorSimulateJet, 6)
    ->Args({4, 0})
    ->Args({0, 8})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_OscillatorSimulateJet, 12)->Args({0, 8})->Unit(benchmark::kMillisecond);

}  // namespace

// pzt identify: a whole fit from the default start, and one cost evaluation with double
// (residuals) and ceres::Jet (residuals and Jacobian), against log length.

#include <map>
#include <memory>

#include <benchmark/benchmark.h>

#include "pzt/identify/generate.hpp"
#include "pzt/identify/identify.hpp"
#include "pzt/identify/model_cost.hpp"
#include "pzt/identify/piezo_stage.hpp"

namespace {

using namespace pzt::identify;

// Triangle logs from the thesis stage at 10 kHz with 10 nm noise: samples = 10 kHz * duration + 1.
const StageLog& TriangleLog(int samples) {
  static std::map<int, StageLog> logs;
  auto it = logs.find(samples);
  if (it == logs.end()) {
    GenerateOptions o;
    o.duration_s = (samples - 1) / o.rate_Hz;
    it = logs.emplace(samples, GenerateLog(pzt::StageParams{}, o)).first;
  }
  return it->second;
}

// The fit pzt identify runs by default: m, b, d, alpha, beta, gamma free with k fixed, plus the
// log's offset and h0 (8 free), or with offset and h0 fixed at their true 0 (6 free).
void BM_IdentifyDefaultStart(benchmark::State& state) {
  const StageLog& log = TriangleLog(static_cast<int>(state.range(0)));
  ParameterSpec spec;
  if (state.range(1) == 6) {
    spec.Fix("offset", 0.0);
    spec.Fix("h0", 0.0);
  }
  IdentifyOptions options;
  int iterations = 0;
  double rmse = 0;
  for (auto _ : state) {
    const IdentifyResult r = Identify({log}, spec, options);
    iterations = r.iterations;
    rmse = r.logs[0].rmse_m;
    benchmark::DoNotOptimize(r.values);
  }
  state.counters["lm_iterations"] = iterations;
  state.counters["rmse_nm"] = rmse * 1e9;
}
BENCHMARK(BM_IdentifyDefaultStart)
    ->Args({10001, 8})
    ->Args({10001, 6})
    ->Args({100001, 8})
    ->Unit(benchmark::kMillisecond);

void EvaluateCost(benchmark::State& state, bool jacobian) {
  const StageLog& log = TriangleLog(static_cast<int>(state.range(0)));
  const pzt::SampledSignal input(log.t_s, log.u_V);
  const ModelPtr model = FindModel("piezo-stage");
  const ModelOptions options;
  std::unique_ptr<ceres::CostFunction> cost(model->MakeCost(
      {&input, &log.y_m, SimulationInput{&input, InitialStateKind::kRest, &options}, false, 0}));
  constexpr int kNuisance = kNuisanceBase + PiezoStage::kStates;
  double physical[PiezoStage::kParameters], nuisance[kNuisance] = {};
  const auto values = PiezoStage::Values(pzt::StageParams{});
  for (int i = 0; i < PiezoStage::kParameters; ++i)
    physical[i] = ToSolver(model->Parameters()[i], values[i]);
  const double* parameters[] = {physical, nuisance};
  std::vector<double> residuals(log.size()), j0(log.size() * PiezoStage::kParameters),
      j1(log.size() * kNuisance);
  double* jacobians[] = {j0.data(), j1.data()};
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        cost->Evaluate(parameters, residuals.data(), jacobian ? jacobians : nullptr));
  }
  state.SetItemsProcessed(state.iterations() * log.size());
}
void BM_CostDouble(benchmark::State& state) { EvaluateCost(state, false); }
void BM_CostJet(benchmark::State& state) { EvaluateCost(state, true); }
BENCHMARK(BM_CostDouble)->Arg(1001)->Arg(10001)->Arg(100001)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CostJet)->Arg(1001)->Arg(10001)->Arg(100001)->Unit(benchmark::kMillisecond);

}  // namespace

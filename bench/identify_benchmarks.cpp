// pzt identify: a whole fit from the default start, and one cost evaluation with double
// (residuals) and ceres::Jet (residuals and Jacobian), against log length.

#include <map>
#include <memory>

#include <benchmark/benchmark.h>

#include "pzt/identify/identify.hpp"
#include "pzt/identify/model_cost.hpp"
#include "pzt/identify/piezo_stage.hpp"
#include "pzt/identify/stage_log.hpp"
#include "pzt/identify/testing/generate.hpp"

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

// How the fit searches: the default (seeded starts screened on a decimated log, the best two
// fully fitted), the default start alone (--screening-starts 0), and the default start plus ten
// random full fits (--screening-starts 0 --multistart 10, the previous way to a global fit).
enum Search { kDefaultSearch, kDefaultStartOnly, kMultistart10 };
IdentifyOptions SearchOptions(int64_t search) {
  IdentifyOptions options;
  if (search != kDefaultSearch) options.screening_starts = 0;
  if (search == kMultistart10) options.multistart = 10;
  return options;
}

void Fit(benchmark::State& state, const StageLog& log, const ParameterSpec& spec,
         const IdentifyOptions& options) {
  int iterations = 0;
  double rmse = 0;
  for (auto _ : state) {
    const IdentifyResult r = Identify({log}, spec, options);
    iterations = r.total_iterations + r.screening_iterations;
    rmse = r.logs[0].rmse_m;
    benchmark::DoNotOptimize(r.values);
  }
  state.counters["lm_iterations"] = iterations;
  state.counters["rmse_nm"] = rmse * 1e9;
}

// The fit pzt identify runs by default: m, b, d, alpha, beta, gamma free with k fixed, plus the
// log's offset and h0 (8 free), or with offset and h0 fixed at their true 0 (6 free); searched
// as range(2) says.
void BM_IdentifyDefaultStart(benchmark::State& state) {
  const StageLog& log = TriangleLog(static_cast<int>(state.range(0)));
  ParameterSpec spec;
  if (state.range(1) == 6) {
    spec.Fix("offset", 0.0);
    spec.Fix("h0", 0.0);
  }
  Fit(state, log, spec, SearchOptions(state.range(2)));
}
BENCHMARK(BM_IdentifyDefaultStart)
    ->ArgNames({"samples", "free", "search"})
    ->Args({10001, 8, kDefaultSearch})
    ->Args({10001, 8, kDefaultStartOnly})
    ->Args({10001, 8, kMultistart10})
    ->Args({10001, 6, kDefaultSearch})
    ->Args({100001, 8, kDefaultSearch})
    ->Unit(benchmark::kMillisecond);

// The PI P-885.91 training log (8,027 samples at 200 Hz) as the documented command reads it.
void BM_IdentifyPi(benchmark::State& state) {
  static const StageLog log = [] {
    LogReadOptions read;
    read.input_column = "1";
    read.output_column = "5";
    read.output_unit = "um";
    read.rate_Hz = 200.0;
    return ReadStageLog(PZT_SOURCE_DIR "/datasets/piezo-pi-p885/Model_Vi_Do.dat", read);
  }();
  Fit(state, log, ParameterSpec{}, SearchOptions(state.range(0)));
}
BENCHMARK(BM_IdentifyPi)
    ->ArgNames({"search"})
    ->Arg(kDefaultSearch)
    ->Arg(kDefaultStartOnly)
    ->Arg(kMultistart10)
    ->Unit(benchmark::kMillisecond);

// One evaluation of the cost of a log started at rest. Jacobian slots: the default fit's 7 (m, b,
// d, alpha, beta, gamma and h0 estimated; range(1) = 7) or all 11 parameters and states.
void EvaluateCost(benchmark::State& state, bool jacobian) {
  const StageLog& log = TriangleLog(static_cast<int>(state.range(0)));
  const pzt::SampledSignal input(log.t_s, log.u_V);
  const ModelPtr model = FindModel("piezo-stage");
  const ModelOptions options;
  LogCostSpec spec{&input, &log.y_m, SimulationInput{&input, InitialStateKind::kRest, &options},
                   false,  0,        {}};
  if (state.range(1) == 7)  // m b k d alpha beta gamma n, x0 v0 h0
    spec.differentiated = {true, true, false, true, true, true, true, false, false, false, true};
  std::unique_ptr<ceres::CostFunction> cost(model->MakeCost(spec));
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
BENCHMARK(BM_CostDouble)
    ->ArgNames({"samples", "slots"})
    ->Args({1001, 11})
    ->Args({10001, 11})
    ->Args({100001, 11})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CostJet)
    ->ArgNames({"samples", "slots"})
    ->Args({1001, 11})
    ->Args({10001, 11})
    ->Args({10001, 7})
    ->Args({100001, 11})
    ->Unit(benchmark::kMillisecond);

}  // namespace

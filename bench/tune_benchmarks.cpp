// Tune benchmarks: the thesis' PSO (4 particles x 20 iterations = 80 evaluations of the 1-s
// hybrid 80 V step; its MATLAB/Simulink run took ~155 s) and a 40-particle swarm on 1 and 2
// threads, which shows what batch evaluation buys; the _Full variants run without early
// abandonment (the baseline of its speed-up, in the same process). Each reports its evaluations and
// best cost, so a faster run that searches less is visible. Figures: notes/tune.md.

#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <string>

#include <benchmark/benchmark.h>

#include "commands.hpp"

#include "pzt/tune/pid_problem.hpp"
#include "pzt/tune/pso.hpp"

namespace pzt::tune {
namespace {

const PidProblem& ThesisIae() {
  static const PidProblem problem = [] {
    PidObjectiveOptions o;
    o.index = IndexKind::kIAE;
    return PidProblem(LoopSpec<double>{}, o);
  }();
  return problem;
}

void RunPso(benchmark::State& state, const PsoOptions& pso, int threads,
            bool early_abandonment = true) {
  TuneOptions options;
  options.threads = threads;
  options.early_abandonment = early_abandonment;
  options.max_evaluations = static_cast<long>(pso.swarm_size) * pso.iterations;
  TuneResult r;
  for (auto _ : state) {
    r = Minimize(Pso(pso), ThesisIae(), options);
    // The const overload only: see Keep in kernel_benchmarks.cpp (Debian's 1.7.1 with GCC 12).
    const double& best = r.value;
    benchmark::DoNotOptimize(best);
  }
  state.counters["evaluations"] = static_cast<double>(r.evaluations);
  state.counters["abandoned"] = static_cast<double>(r.abandoned_evaluations);
  state.counters["best_iae"] = r.value;
  state.counters["ms_per_evaluation"] =
      benchmark::Counter(static_cast<double>(r.evaluations) * state.iterations(),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// The thesis procedure as published: its initialisation Kp, Ki ~ U(0, 1), Kd ~ U(0, 0.01).
void BM_ThesisPso_80Evaluations(benchmark::State& state) { RunPso(state, ThesisPsoOptions(), 1); }
BENCHMARK(BM_ThesisPso_80Evaluations)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same swarm initialised uniformly in the default bounds (our default): larger gains,
// stiffer loops, more integrator steps per evaluation.
void BM_ThesisPsoUniformInit_80Evaluations(benchmark::State& state) {
  PsoOptions pso = ThesisPsoOptions();
  pso.initialization = "uniform";
  RunPso(state, pso, 1);
}
BENCHMARK(BM_ThesisPsoUniformInit_80Evaluations)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same run with every evaluation in full (TuneOptions::early_abandonment off): the
// baseline of the two above, the same swarm and the same best point.
void BM_ThesisPso_80Evaluations_Full(benchmark::State& state) {
  RunPso(state, ThesisPsoOptions(), 1, false);
}
BENCHMARK(BM_ThesisPso_80Evaluations_Full)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_ThesisPsoUniformInit_80Evaluations_Full(benchmark::State& state) {
  PsoOptions pso = ThesisPsoOptions();
  pso.initialization = "uniform";
  RunPso(state, pso, 1, false);
}
BENCHMARK(BM_ThesisPsoUniformInit_80Evaluations_Full)->Unit(benchmark::kMillisecond)->UseRealTime();

// 40 particles x 10 iterations; the argument is the thread count.
void BM_Pso40Particles(benchmark::State& state) {
  PsoOptions pso;
  pso.swarm_size = 40;
  pso.iterations = 10;
  RunPso(state, pso, static_cast<int>(state.range(0)));
}
BENCHMARK(BM_Pso40Particles)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The whole `pzt tune --tuner pso --index itse+ae --budget 80 --seed 1 --out g.json` in
// process (RunCommandLine): the swarm initialised across the box, the margins check of the
// best point, the records and the JSON file, beside the 80 simulations. The command's own
// wall_time_s is the tuner alone; this is what the user waits for (short of process start).
void BM_TuneCommandPso_80Evaluations(benchmark::State& state) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("pzt_bench_tune_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string out = (dir / "g.json").string();
  for (auto _ : state) {
    std::ostringstream captured;
    cli::RunCommandLine({"tune", "--tuner", "pso", "--index", "itse+ae", "--budget", "80", "--seed",
                         "1", "--out", out},
                        &captured);
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_TuneCommandPso_80Evaluations)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace pzt::tune

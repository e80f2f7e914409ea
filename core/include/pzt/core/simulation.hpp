#pragma once
// Running a LoopSpec over a horizon: the one entry point that simulate, reproduce, the tuners
// and the benchmarks share.

#include <string>
#include <vector>

#include "pzt/core/indices.hpp"
#include "pzt/core/integrator.hpp"
#include "pzt/core/stage_loop.hpp"

namespace pzt {

struct SimulationOptions {
  double t_end_s = 1.0;   // horizon [s], starting at t = 0
  OutputSchedule output;  // when samples are reported
  IntegratorOptions integrator;
  // A run stops as diverged when |x| exceeds this [m]; real strokes are ~1e-4 m.
  double divergence_limit_m = 1.0;
  void Validate() const;
};

template <typename T>
struct SimulationResultT {
  IndicesT<T> indices;  // of e in volts over [0, t_end_s reached]
  IntegrationStats stats;
  T final_x_m = T(0.0);
  bool ok() const { return stats.status == IntegrationStatus::kSuccess; }
};
using SimulationResult = SimulationResultT<double>;

// Completes a spec: validates it (double specs) and designs the observer gain from the model.
LoopSpec<double> PrepareLoopSpec(LoopSpec<double> spec);

template <typename T, class OnSample>
SimulationResultT<T> SimulateLoop(const LoopSpec<T>& spec, const SimulationOptions& options,
                                  OnSample&& on_sample) {
  StageLoop<T> loop(spec, options.divergence_limit_m);
  using State = typename StageLoop<T>::State;
  State y = loop.Initialize();
  SimulationResultT<T> result;
  result.stats = Integrate(
      loop, y, 0.0, options.t_end_s, options.integrator, options.output,
      [&](double t, Side side, const State& state) { on_sample(loop.Sample(t, side, state)); });
  using L = StageLoop<T>;
  result.indices = {y[L::kIae], y[L::kIse], y[L::kItae], y[L::kItse]};
  result.final_x_m = y[L::kX];
  return result;
}

template <typename T>
SimulationResultT<T> SimulateLoop(const LoopSpec<T>& spec, const SimulationOptions& options) {
  return SimulateLoop(spec, options, [](const LoopSample<T>&) {});
}

// Samples of a double run, column by column.
struct Trace {
  std::vector<double> t_s, u_ref_V, u_V, x_m, h_m, hhat_m, e_V;
  void Append(const LoopSample<double>& s);
  void Reserve(size_t samples);
  size_t size() const { return t_s.size(); }
};

SimulationResult SimulateTrace(const LoopSpec<double>& spec, const SimulationOptions& options,
                               Trace* trace);

}  // namespace pzt

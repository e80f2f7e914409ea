#pragma once
// Running a LoopSpec over a horizon: the one entry point that simulate, reproduce, the tuners
// and the benchmarks share.

#include <limits>
#include <string>
#include <vector>

#include "pzt/core/indices.hpp"
#include "pzt/core/integrator.hpp"
#include "pzt/core/stage_loop.hpp"

namespace pzt {

// Stops a run early once it cannot end below a bound: every index integrates a non-negative
// integrand, so the running value only grows, and once (scale-converted, as
// IndicesT::Scaled) index > above_value, the final one is above it too. A tuner that only asks
// "is this point better than b?" (PSO's personal best) skips the rest of the run
// (tune/objective.hpp). Checked wherever the run reports a sample: ask for every_step.
struct EarlyAbandonment {
  IndexKind index = IndexKind::kIAE;
  CompositeWeights weights;
  double scale = 1.0;  // the error-unit factor the index is compared in
  double above_value = std::numeric_limits<double>::infinity();  // infinity: never
  bool active() const { return above_value < std::numeric_limits<double>::infinity(); }
};

struct SimulationOptions {
  double t_end_s = 1.0;   // horizon [s], starting at t = 0
  OutputSchedule output;  // when samples are reported
  IntegratorOptions integrator;
  // A run stops as diverged when |x| exceeds this [m]; real strokes are ~1e-4 m.
  double divergence_limit_m = 1.0;
  EarlyAbandonment abandonment;  // inactive by default
  void Validate() const;
};

template <typename T>
struct SimulationResultT {
  IndicesT<T> indices;  // of e in volts over [0, t_end_s reached]
  IntegrationStats stats;
  T final_x_m = T(0.0);
  // Stopped by options.abandonment at stats.t_end_s: indices are those reached then, a lower
  // bound on the full run's that is above the bound.
  bool abandoned = false;
  bool ok() const { return stats.status == IntegrationStatus::kSuccess; }
};
using SimulationResult = SimulationResultT<double>;

// Completes a spec: validates it (double specs) and designs the observer gain from the model.
LoopSpec<double> PrepareLoopSpec(LoopSpec<double> spec);

namespace detail {
struct RunAbandoned {};  // thrown out of the integrator by SimulateLoop's sample callback
}  // namespace detail

template <typename T, class OnSample>
SimulationResultT<T> SimulateLoop(const LoopSpec<T>& spec, const SimulationOptions& options,
                                  OnSample&& on_sample) {
  StageLoop<T> loop(spec, options.divergence_limit_m);
  using State = typename StageLoop<T>::State;
  using L = StageLoop<T>;
  State y = loop.Initialize();
  SimulationResultT<T> result;
  const EarlyAbandonment& abandon = options.abandonment;
  try {
    result.stats = Integrate(
        loop, y, 0.0, options.t_end_s, options.integrator, options.output,
        [&](double t, Side side, const State& state) {
          on_sample(loop.Sample(t, side, state));
          if (!abandon.active()) return;
          const IndicesT<T> running = L::IndicesOf(state);
          if (ScalarValue(running.Scaled(abandon.scale).Get(abandon.index, abandon.weights)) >
              abandon.above_value) {
            result.indices = running;
            result.final_x_m = state[L::kX];
            result.stats.t_end_s = t;
            throw detail::RunAbandoned{};
          }
        });
  } catch (const detail::RunAbandoned&) {
    result.abandoned = true;
    return result;
  }
  result.indices = L::IndicesOf(y);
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

// Kernel benchmarks: one derivative evaluation, one exact hysteresis update, and the 1-s
// simulations of a thesis step response. Each simulation reports the relative error of its IAE
// against a converged reference (counter iae_rel_error), so speed is never bought with accuracy
// unnoticed. Baselines in the same run: BM_HybridStep80V_1s_RK4_10us, the fixed-step RK4 at
// dt = 1e-5 s a straightforward script uses, and the _DP45 / _Ros34 variants, each method on
// its own whatever the default is.

#include <ceres/jet.h>

#include <benchmark/benchmark.h>

#include "pzt/core/hysteresis.hpp"
#include "pzt/core/sampled_data.hpp"
#include "pzt/core/simulation.hpp"
#include "pzt/export/discrete.hpp"
#include "pzt/thesis/thesis.hpp"

namespace pzt {
namespace {

// Google Benchmark 1.7.1 (Debian 12) miscompiles DoNotOptimize on non-const lvalues with GCC 12
// at -O3 (its "+m,r" constraint): results read back as zero. Only the const overload is used.
template <class T>
void Keep(const T& value) {
  benchmark::DoNotOptimize(value);
}

LoopSpec<double> HybridStep(const PidGains& gains = ThesisStepTable().back().gains) {
  LoopSpec<double> spec;
  spec.gains = gains;  // default: the ITSE+AE row
  spec.reference = std::make_shared<StepSignal>(80.0);
  return PrepareLoopSpec(spec);
}

LoopSpec<double> OpenLoopTriangle() {
  LoopSpec<double> spec;
  spec.controller.mode = LoopMode::kOpenLoop;
  spec.reference = std::make_shared<TriangleSignal>(80.0, 1.0);
  return PrepareLoopSpec(spec);
}

double ConvergedIae(const LoopSpec<double>& spec) {
  SimulationOptions o;
  o.integrator.method = IntegratorMethod::kDormandPrince45;
  o.integrator.relative_tolerance = o.integrator.absolute_tolerance = 1e-12;
  return SimulateLoop(spec, o).indices[IndexKind::kIAE];
}

void RunSimulation(benchmark::State& state, const LoopSpec<double>& spec,
                   const SimulationOptions& options) {
  const double reference = ConvergedIae(spec);
  SimulationResult r;
  for (auto _ : state) {
    r = SimulateLoop(spec, options);
    Keep(r.indices[IndexKind::kIAE]);
  }
  state.counters["iae_rel_error"] = std::abs(r.indices[IndexKind::kIAE] - reference) / reference;
  state.counters["steps"] = static_cast<double>(r.stats.steps);
  state.counters["derivative_evaluations"] = static_cast<double>(r.stats.derivative_evaluations);
  state.counters["rejected"] = static_cast<double>(r.stats.rejected_steps);
  state.counters["jacobians"] = static_cast<double>(r.stats.jacobians);
}

void BM_HybridStep80V_1s(benchmark::State& state) {
  RunSimulation(state, HybridStep(), SimulationOptions{});
}
BENCHMARK(BM_HybridStep80V_1s)->Unit(benchmark::kMicrosecond);

SimulationOptions WithMethod(IntegratorMethod method) {
  SimulationOptions o;
  o.integrator.method = method;
  return o;
}

void BM_HybridStep80V_1s_DP45(benchmark::State& state) {
  RunSimulation(state, HybridStep(), WithMethod(IntegratorMethod::kDormandPrince45));
}
BENCHMARK(BM_HybridStep80V_1s_DP45)->Unit(benchmark::kMicrosecond);

void BM_HybridStep80V_1s_Ros34(benchmark::State& state) {
  RunSimulation(state, HybridStep(), WithMethod(IntegratorMethod::kRosenbrock34));
}
BENCHMARK(BM_HybridStep80V_1s_Ros34)->Unit(benchmark::kMicrosecond);

// Gains at the corner of the default box: the stiffest loop a tuner initialised across the box
// evaluates.
const PidGains kStiffGains{300.0, 300.0, 0.1};

void BM_HybridStep80V_1s_StiffGains(benchmark::State& state) {
  RunSimulation(state, HybridStep(kStiffGains), SimulationOptions{});
}
BENCHMARK(BM_HybridStep80V_1s_StiffGains)->Unit(benchmark::kMicrosecond);

void BM_HybridStep80V_1s_StiffGains_Ros34(benchmark::State& state) {
  RunSimulation(state, HybridStep(kStiffGains), WithMethod(IntegratorMethod::kRosenbrock34));
}
BENCHMARK(BM_HybridStep80V_1s_StiffGains_Ros34)->Unit(benchmark::kMicrosecond);

void BM_HybridStep80V_1s_StiffGains_DP45(benchmark::State& state) {
  RunSimulation(state, HybridStep(kStiffGains), WithMethod(IntegratorMethod::kDormandPrince45));
}
BENCHMARK(BM_HybridStep80V_1s_StiffGains_DP45)->Unit(benchmark::kMicrosecond);

// The exported hybrid controller (discretised PID, observer and feedforward) at 10 kHz on the
// stage for 1 s, the thesis' ITSE+AE gains: the run of `pzt export --verify` and of tuning for
// a deployment target. Its ratio to BM_HybridStep80V_1s is the sampled-data row of
// docs/benchmarks.md; _NoTrace the indices alone.
void SampledDataHybrid10kHz(benchmark::State& state, bool with_trace) {
  DiscretizationOptions discretization;
  discretization.sample_time_s = 1e-4;
  const DiscreteControllerDesign design = DesignDiscreteController(
      ControllerOptions{}, ThesisStepTable().back().gains, StageParams{}, discretization);
  const auto reference = std::make_shared<StepSignal>(80.0);
  SampledDataResult r;
  for (auto _ : state) {
    DiscreteController controller(design);
    r = SimulateSampledData(
        StageParams{}, design.model.d_m_per_V, reference,
        [&](double, double u_ref, double y) { return controller.Step(u_ref, y); },
        discretization.sample_time_s, SimulationOptions{}, SampledStart::kFirstCommand, with_trace);
    Keep(r.indices[IndexKind::kIAE]);
  }
  state.counters["iae"] = r.indices[IndexKind::kIAE];
  state.counters["samples"] = static_cast<double>(r.trace.size());
}
void BM_SampledDataHybrid10kHz_1s(benchmark::State& state) { SampledDataHybrid10kHz(state, true); }
BENCHMARK(BM_SampledDataHybrid10kHz_1s)->Unit(benchmark::kMicrosecond);
void BM_SampledDataHybrid10kHz_1s_NoTrace(benchmark::State& state) {
  SampledDataHybrid10kHz(state, false);
}
BENCHMARK(BM_SampledDataHybrid10kHz_1s_NoTrace)->Unit(benchmark::kMicrosecond);

void BM_HybridStep80V_1s_RK4_10us(benchmark::State& state) {
  SimulationOptions o;
  o.integrator.method = IntegratorMethod::kRungeKutta4;
  o.integrator.fixed_step_s = 1e-5;
  RunSimulation(state, HybridStep(), o);
}
BENCHMARK(BM_HybridStep80V_1s_RK4_10us)->Unit(benchmark::kMicrosecond);

void BM_OpenLoopTriangle_1s(benchmark::State& state) {
  RunSimulation(state, OpenLoopTriangle(), SimulationOptions{});
}
BENCHMARK(BM_OpenLoopTriangle_1s)->Unit(benchmark::kMicrosecond);

// The hybrid step with the three gains as Jets: value and gradient, as the gradient tuners use.
void BM_HybridStep80V_1s_GainGradient(benchmark::State& state) {
  using J = ceres::Jet<double, 3>;
  const LoopSpec<double> d = HybridStep();
  const LoopSpec<J> spec =
      LoopSpecWithGains<J>(d, {J(d.gains.kp, 0), J(d.gains.ki, 1), J(d.gains.kd, 2)});
  SimulationResultT<J> r;
  for (auto _ : state) {
    r = SimulateLoop(spec, SimulationOptions{});
    Keep(r.indices[IndexKind::kIAE].v);
  }
  state.counters["steps"] = static_cast<double>(r.stats.steps);
}

BENCHMARK(BM_HybridStep80V_1s_GainGradient)->Unit(benchmark::kMicrosecond);

// One derivative evaluation of the hybrid loop in mid-transient.
void BM_KernelDerivatives(benchmark::State& state) {
  StageLoop<double> loop(HybridStep());
  auto y = loop.Initialize();
  y[StageLoop<double>::kX] = 3e-5;
  y[StageLoop<double>::kV] = 0.02;
  StageLoop<double>::State dy;
  const double t = 1e-3;
  for (auto _ : state) {
    Keep(loop.Derivatives(t, Side::kRight, y, dy));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_KernelDerivatives);

void BM_HysteresisAdvance(benchmark::State& state) {
  const auto c = HysteresisCoefficients<double>::FromStage(StageParams{});
  volatile double h_in = -2e-6, du_in = 3.0;  // volatile: not folded into constants
  for (auto _ : state) Keep(AdvanceHysteresis(c, double(h_in), double(du_in)));
}
BENCHMARK(BM_HysteresisAdvance);

}  // namespace
}  // namespace pzt

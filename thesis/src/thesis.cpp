#include "pzt/thesis/thesis.hpp"

#include <cmath>

namespace pzt {

const std::vector<PublishedStepRow>& ThesisStepTable() {
  static const std::vector<PublishedStepRow> rows = {
      {IndexKind::kIAE, {80.0408, 79.1211, 0.0251}, 0.92, 2.5, 2.0, 1.2},
      {IndexKind::kITAE, {80.0642, 72.0295, 0.0245}, 0.9, 2.6, 2.0, 1.8},
      {IndexKind::kISE, {92.3313, 82.2100, 0.0148}, 0.6, 9.6, 1.8, 1.1},
      {IndexKind::kITSE, {113.3382, 80.2728, 0.0151}, 0.5, 13.7, 2.0, 1.9},
      {IndexKind::kITSEPlusAE, {62.6100, 80.0102, 0.0301}, 1.0, 0.0, 1.6, 0.0},
  };
  return rows;
}

PidGains ThesisTriangleGains() { return {62.6, 80.0, 0.03}; }
PublishedTriangle ThesisOpenLoopTriangle() { return {-7.43, 7.5, 10.402}; }
PublishedTriangle ThesisFeedforwardTriangle() { return {-3.25, 3.25, 4.507}; }
PublishedTriangle ThesisHybridTriangle() { return {-0.079, 0.071, 0.109}; }

namespace {

constexpr double kAmplitude_V = 80.0;

LoopSpec<double> ThesisSpec(LoopMode mode, const PidGains& gains, SignalPtr reference) {
  LoopSpec<double> spec;
  spec.controller.mode = mode;
  spec.gains = gains;
  spec.reference = std::move(reference);
  return PrepareLoopSpec(spec);
}

SimulationOptions TraceOptions(const ReproduceOptions& o) {
  SimulationOptions sim;
  sim.t_end_s = 1.0;
  sim.output.interval_s = o.sample_interval_s;
  sim.integrator = o.integrator;
  return sim;
}

}  // namespace

TriangleResult RunThesisTriangle(LoopMode mode, const PidGains& gains,
                                 const ReproduceOptions& options) {
  const auto spec = ThesisSpec(mode, gains, std::make_shared<TriangleSignal>(kAmplitude_V, 1.0));
  TriangleResult out;
  SimulateTrace(spec, TraceOptions(options), &out.trace);
  const double d = spec.plant.d_m_per_V;
  std::vector<double> error_um(out.trace.size());
  for (size_t i = 0; i < error_um.size(); ++i)
    error_um[i] = (d * out.trace.u_ref_V[i] - out.trace.x_m[i]) * 1e6;
  const ErrorStats stats = ComputeErrorStats(out.trace.t_s, error_um, 0.0, 1.0);
  out.errors = {stats.min, stats.max, 100.0 * stats.max_abs / (d * 1e6 * kAmplitude_V)};
  return out;
}

StepRowResult RunThesisStep(IndexKind index, const PidGains& gains,
                            const ReproduceOptions& options) {
  const auto spec =
      ThesisSpec(LoopMode::kHybrid, gains, std::make_shared<StepSignal>(kAmplitude_V));
  StepRowResult row;
  row.index = index;
  row.gains = gains;
  const SimulationResult result = SimulateTrace(spec, TraceOptions(options), &row.trace);
  row.indices = result.indices;
  const double target_m = spec.model.d_m_per_V * kAmplitude_V;
  row.info = ComputeStepInfo(row.trace.t_s, row.trace.x_m, options.step_info, target_m);
  row.steady_state_error_nm = row.info.steady_state_error * 1e9;
  return row;
}

ThesisReproduction ReproduceThesis(const ReproduceOptions& options) {
  ThesisReproduction r;
  {
    // Open-loop 80 V step: the error r - x at t = 0, before the stage moves.
    const auto spec =
        ThesisSpec(LoopMode::kOpenLoop, {}, std::make_shared<StepSignal>(kAmplitude_V));
    SimulationOptions sim;
    sim.t_end_s = 1e-6;
    sim.integrator = options.integrator;
    SimulateLoop(spec, sim, [&](const LoopSample<double>& s) {
      if (s.t_s == 0.0)
        r.open_loop_step_initial_error_um = (spec.plant.d_m_per_V * s.u_ref_V - s.x_m) * 1e6;
    });
  }
  r.open_loop = RunThesisTriangle(LoopMode::kOpenLoop, {}, options);
  r.feedforward = RunThesisTriangle(LoopMode::kFeedforward, {}, options);
  r.hybrid = RunThesisTriangle(LoopMode::kHybrid, ThesisTriangleGains(), options);
  ControllerOptions controller;
  r.observer = DesignObserver(StageParams{}, controller.observer_poles_rad_per_s);
  for (const auto& row : ThesisStepTable())
    r.steps.push_back(RunThesisStep(row.index, row.gains, options));
  return r;
}

}  // namespace pzt

#include "pzt/export/verify.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/core/sampled_data.hpp"
#include "pzt/core/simulation.hpp"
#include "pzt/export/targets.hpp"

namespace pzt {

namespace {

struct DiscreteRun {
  Indices indices;
  bool stable;
  Trace trace;
  CommandRecord commanded;
};

DiscreteRun RunDiscrete(const ExportSpec& spec, const StageParams& plant, const VerifyOptions& o,
                        SampledStart start) {
  auto record = std::make_shared<CommandRecord>();
  SimulationOptions sim;
  sim.t_end_s = o.t_end_s;
  const SampledDataResult r =
      SimulateSampledData(plant, spec.design.model.d_m_per_V, o.scenario,
                          DeployedLaw(o.target, spec, o.computation_delay, record),
                          spec.design.discretization.sample_time_s, sim, start);
  // A diverged run is unstable; VerifyExport also checks the final error.
  const bool stable =
      r.status == IntegrationStatus::kSuccess && std::isfinite(r.indices[IndexKind::kIAE]);
  return {r.indices, stable, r.trace, *record};
}

void CheckFinite(const DiscreteControllerDesign& d) {
  const double values[] = {d.pid.kp,
                           d.pid.i_c0,
                           d.pid.i_c1,
                           d.pid.d_a1,
                           d.pid.d_b0,
                           d.pid.d_b1,
                           d.observer.phi.sum(),
                           d.observer.gamma_u.sum(),
                           d.observer.gamma_y.sum()};
  for (double v : values)
    if (!std::isfinite(v))
      throw InvalidArgument(
          "the discrete controller has non-finite coefficients (Ts = " +
          std::to_string(d.discretization.sample_time_s) +
          " s against the observer poles and the derivative filter); choose a smaller --ts");
}

Ringing RingingAfterArrival(const Trace& t, double final_m) {
  return MeasureRinging(t.t_s, t.u_V, ArrivalTime(t.t_s, t.x_m, final_m));
}

}  // namespace

VerifyResult VerifyExport(const ExportSpec& spec, const StageParams& plant,
                          const VerifyOptions& options) {
  VerifyOptions o = options;
  if (!o.scenario) o.scenario = std::make_shared<StepSignal>(80.0);
  const auto& design = spec.design;
  const double ts = design.discretization.sample_time_s;
  if (!(o.t_end_s > ts))
    throw InvalidArgument("the verification horizon " + std::to_string(o.t_end_s) +
                          " s does not exceed one sample (Ts = " + std::to_string(ts) +
                          " s); give a longer --t-end or a smaller --ts");
  if (o.t_end_s / ts > 1e7)
    throw InvalidArgument("the verification would take " + std::to_string(o.t_end_s / ts) +
                          " samples (horizon / Ts); at most 1e7: shorten --t-end or raise --ts");
  CheckFinite(design);
  VerifyResult out;
  out.not_carried = NotCarried(o.target, spec);

  LoopSpec<double> loop;
  loop.plant = plant;
  loop.model = design.model;
  loop.gains = design.gains;
  loop.controller = design.controller;
  loop.reference = o.scenario;
  loop = PrepareLoopSpec(loop);
  SimulationOptions sim;
  sim.t_end_s = o.t_end_s;
  sim.output.interval_s = std::min(1e-5, ts);
  Trace continuous_trace;
  const SimulationResult c = SimulateTrace(loop, sim, &continuous_trace);
  out.continuous = c.indices;

  const DiscreteRun d = RunDiscrete(spec, plant, o, o.initial_state);
  out.discrete = d.indices;
  out.commanded = d.commanded;
  out.stable = d.stable && c.ok();
  if (!d.trace.u_V.empty()) {
    const auto [lo, hi] = std::minmax_element(d.trace.u_V.begin(), d.trace.u_V.end());
    out.applied_min_V = *lo;
    out.applied_max_V = *hi;
  }
  // A final error 100x the continuous one also counts as unstable: a limit cycle or a slow
  // divergence that has not reached the divergence limit within the horizon.
  if (out.stable && !d.trace.e_V.empty() && !continuous_trace.e_V.empty()) {
    const double tail_d = std::abs(d.trace.e_V.back()),
                 tail_c = std::abs(continuous_trace.e_V.back());
    if (tail_d > 100 * tail_c + 1.0) out.stable = false;
  }
  const double jc = c.indices.Get(o.index), jd = d.indices.Get(o.index);
  out.degradation = (jd - jc) / jc;
  out.sampling_degradation =
      o.initial_state == SampledStart::kFirstCommand
          ? out.degradation
          : (RunDiscrete(spec, plant, o, SampledStart::kFirstCommand).indices.Get(o.index) - jc) /
                jc;

  const double final_m = design.model.d_m_per_V * o.scenario->Value(o.t_end_s);
  if (out.stable) {
    out.continuous_ringing = RingingAfterArrival(continuous_trace, final_m);
    out.discrete_ringing = RingingAfterArrival(d.trace, final_m);
  }
  if (o.scenario->ToJson().at("kind") == "step" && out.stable) {
    try {
      out.continuous_step =
          ComputeStepInfo(continuous_trace.t_s, continuous_trace.x_m, {}, final_m);
      out.discrete_step = ComputeStepInfo(d.trace.t_s, d.trace.x_m, {}, final_m);
      out.has_step_info = true;
    } catch (const std::exception&) {
      out.has_step_info = false;
    }
  }
  if (out.commanded.beyond_limits > 0) {
    std::ostringstream w;
    w << "the " << o.target << " law commands outside the limits in " << out.commanded.beyond_limits
      << " of " << out.commanded.samples << " samples (" << out.commanded.min_V << " to "
      << out.commanded.max_V << " V); the verified run assumes the amplifier clamps them";
    out.warnings.push_back(w.str());
  }

  if (out.stable && out.degradation > o.allowed_degradation &&
      out.sampling_degradation <= o.allowed_degradation) {
    std::ostringstream w;
    w << IndexName(o.index) << " degrades by " << 100 * out.degradation << " % at Ts = " << ts
      << " s (allowed " << 100 * o.allowed_degradation << " %), of which sampling costs only "
      << 100 * out.sampling_degradation
      << " %: the rest is the start at rest at 0 V, which the continuous design does not see "
         "(it starts h = 0 at the first command); tune for it with pzt tune --target "
      << o.target << " --ts " << ts;
    out.warnings.push_back(w.str());
  } else if (!out.stable || out.degradation > o.allowed_degradation) {
    std::ostringstream w;
    if (!out.stable)
      w << "the loop is unstable at Ts = " << ts << " s";
    else
      w << IndexName(o.index) << " degrades by " << 100 * out.degradation << " % at Ts = " << ts
        << " s (allowed " << 100 * o.allowed_degradation << " %; sampling alone "
        << 100 * out.sampling_degradation << " %)";
    // The largest Ts / 2^k that holds, down to Ts / 1024 or a million samples per horizon.
    for (int k = 1; k <= 10 && o.t_end_s / (ts / std::pow(2.0, k)) <= 1e6; ++k) {
      DiscretizationOptions trial = design.discretization;
      trial.sample_time_s = ts / std::pow(2.0, k);
      // A default filter follows the sample time; a chosen one stays.
      ExportSpec candidate = spec;
      candidate.design =
          DesignDiscreteController(design.controller, design.gains, design.model, trial);
      // Like for like: a smaller Ts mends the sampling, not the start at rest.
      const DiscreteRun r = RunDiscrete(candidate, plant, o, SampledStart::kFirstCommand);
      if (r.stable && (r.indices.Get(o.index) - jc) / jc <= o.allowed_degradation) {
        out.suggested_sample_time_s = trial.sample_time_s;
        break;
      }
    }
    if (out.suggested_sample_time_s > 0)
      w << "; Ts = " << out.suggested_sample_time_s << " s holds the design";
    else
      w << "; no smaller Ts tried holds it: retune for the target (pzt tune --target " << o.target
        << " --ts " << ts << "), or check the derivative filter (--tf) and the limits";
    out.warnings.push_back(w.str());
  }
  return out;
}

VerifyResult VerifyDiscreteDesign(const DiscreteControllerDesign& design, const StageParams& plant,
                                  const VerifyOptions& options) {
  ExportSpec spec;
  spec.design = design;
  VerifyOptions o = options;
  o.target = "pzt";
  return VerifyExport(spec, plant, o);
}

}  // namespace pzt

#include "pzt/export/verify.hpp"

#include <cmath>
#include <sstream>

#include "pzt/core/sampled_data.hpp"
#include "pzt/core/simulation.hpp"

namespace pzt {

namespace {

struct DiscreteRun {
  Indices indices;
  bool stable;
  Trace trace;
};

DiscreteRun RunDiscrete(const DiscreteControllerDesign& design, const StageParams& plant,
                        const VerifyOptions& o) {
  DiscreteController controller(design);
  SimulationOptions sim;
  sim.t_end_s = o.t_end_s;
  const SampledDataResult r = SimulateSampledData(
      plant, design.model.d_m_per_V, o.scenario,
      [&](double, double u_ref, double y) { return controller.Step(u_ref, y); },
      design.discretization.sample_time_s, sim);
  // A diverged run is unstable; VerifyDiscreteDesign also checks the final error.
  const bool stable = r.status == IntegrationStatus::kSuccess && std::isfinite(r.indices.iae);
  return {r.indices, stable, r.trace};
}

}  // namespace

VerifyResult VerifyDiscreteDesign(const DiscreteControllerDesign& design, const StageParams& plant,
                                  const VerifyOptions& options) {
  VerifyOptions o = options;
  if (!o.scenario) o.scenario = std::make_shared<StepSignal>(80.0);
  VerifyResult out;

  LoopSpec<double> spec;
  spec.plant = plant;
  spec.model = design.model;
  spec.gains = design.gains;
  spec.controller = design.controller;
  spec.reference = o.scenario;
  spec = PrepareLoopSpec(spec);
  SimulationOptions sim;
  sim.t_end_s = o.t_end_s;
  sim.output.interval_s = std::min(1e-5, design.discretization.sample_time_s);
  Trace continuous_trace;
  const SimulationResult c = SimulateTrace(spec, sim, &continuous_trace);
  out.continuous = c.indices;

  const DiscreteRun d = RunDiscrete(design, plant, o);
  out.discrete = d.indices;
  out.stable = d.stable && c.ok();
  // A final error 100x the continuous one also counts as unstable: a limit cycle or a slow
  // divergence that has not reached the divergence limit within the horizon.
  if (out.stable && !d.trace.e_V.empty() && !continuous_trace.e_V.empty()) {
    const double tail_d = std::abs(d.trace.e_V.back()),
                 tail_c = std::abs(continuous_trace.e_V.back());
    if (tail_d > 100 * tail_c + 1.0) out.stable = false;
  }
  const double jc = c.indices.Get(o.index), jd = d.indices.Get(o.index);
  out.degradation = (jd - jc) / jc;

  if (o.scenario->ToJson().at("kind") == "step" && out.stable) {
    const double final_m = design.model.d_m_per_V * o.scenario->Value(o.t_end_s);
    try {
      out.continuous_step =
          ComputeStepInfo(continuous_trace.t_s, continuous_trace.x_m, {}, final_m);
      out.discrete_step = ComputeStepInfo(d.trace.t_s, d.trace.x_m, {}, final_m);
      out.has_step_info = true;
    } catch (const std::exception&) {
      out.has_step_info = false;
    }
  }

  if (!out.stable || out.degradation > o.allowed_degradation) {
    std::ostringstream w;
    const double ts = design.discretization.sample_time_s;
    if (!out.stable)
      w << "the loop is unstable at Ts = " << ts << " s";
    else
      w << IndexName(o.index) << " degrades by " << 100 * out.degradation << " % at Ts = " << ts
        << " s (allowed " << 100 * o.allowed_degradation << " %)";
    // The largest Ts / 2^k that holds, down to Ts / 1024 or a million samples per horizon.
    for (int k = 1; k <= 10 && o.t_end_s / (ts / std::pow(2.0, k)) <= 1e6; ++k) {
      DiscretizationOptions trial = design.discretization;
      trial.sample_time_s = ts / std::pow(2.0, k);
      // A default filter follows the sample time; a chosen one stays.
      const auto candidate =
          DesignDiscreteController(design.controller, design.gains, design.model, trial);
      const DiscreteRun r = RunDiscrete(candidate, plant, o);
      if (r.stable && (r.indices.Get(o.index) - jc) / jc <= o.allowed_degradation) {
        out.suggested_sample_time_s = trial.sample_time_s;
        break;
      }
    }
    if (out.suggested_sample_time_s > 0)
      w << "; Ts = " << out.suggested_sample_time_s << " s holds the design";
    else
      w << "; no smaller Ts tried holds it: check the derivative filter (--tf) and the limits";
    out.warnings.push_back(w.str());
  }
  return out;
}

}  // namespace pzt

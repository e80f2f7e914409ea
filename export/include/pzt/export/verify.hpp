#pragma once
// Does the design still hold once deployed? The continuous plant under the target's own
// discrete law (zero-order hold at Ts, optionally one sample of computation delay, the
// amplifier clamping to the limits) against the continuous design, on the tuning scenario.

#include <string>
#include <vector>

#include "pzt/core/indices.hpp"
#include "pzt/core/ringing.hpp"
#include "pzt/core/sampled_data.hpp"
#include "pzt/core/signals.hpp"
#include "pzt/core/step_metrics.hpp"
#include "pzt/export/controller_export.hpp"
#include "pzt/export/targets.hpp"

namespace pzt {

struct VerifyOptions {
  SignalPtr scenario;    // default: the thesis' 80 V step
  double t_end_s = 1.0;  // horizon [s]
  IndexKind index = IndexKind::kIAE;
  double allowed_degradation = 0.10;  // warn above (J_discrete - J_continuous) / J_continuous
  std::string target = "pzt";         // whose law runs (MakeTargetLaw's names)
  bool computation_delay = false;     // the command of sample k applied at k + 1
  // The stage when the first command arrives. The continuous design starts h = 0 at its first
  // command; from rest the first held voltage is a step from 0 V, which the hysteresis takes
  // (5.4 um for 0 -> 80 V on the thesis stage), so the deployed loop starts off the design.
  SampledStart initial_state = SampledStart::kRestAtZero;
};

struct VerifyResult {
  Indices continuous, discrete;  // of e in volts; discrete = under the target's law
  bool has_step_info = false;
  StepInfo continuous_step, discrete_step;
  bool stable = true;
  double degradation = 0.0;  // relative change of the chosen index, from options.initial_state
  // The part of it that sampling costs: the target's law started as the design is (h = 0 at
  // the first command), like for like; a smaller Ts can only mend this part.
  double sampling_degradation = 0.0;
  double suggested_sample_time_s = 0.0;  // when degraded or unstable: the largest Ts/2^k that holds
  CommandRecord commanded;               // the target's commands before the amplifier clamp
  double applied_min_V = 0.0, applied_max_V = 0.0;  // of the held voltage
  Ringing continuous_ringing, discrete_ringing;     // of the applied voltage after arrival
  std::vector<std::string> not_carried;             // of the design, by the target's file
  std::vector<std::string> warnings;
};

// Throws InvalidArgument for a sample time the horizon cannot hold (Ts >= t_end, or more than
// 1e7 samples) and for non-finite discrete coefficients.
VerifyResult VerifyExport(const ExportSpec& spec, const StageParams& plant,
                          const VerifyOptions& options);
// The pzt law of a design alone (VerifyExport with target "pzt", micrometres).
VerifyResult VerifyDiscreteDesign(const DiscreteControllerDesign& design, const StageParams& plant,
                                  const VerifyOptions& options);

}  // namespace pzt

#pragma once
// Does the design still hold once discretised? The continuous plant under the exported discrete
// controller (zero-order hold at Ts) against the continuous design, on the tuning scenario.

#include <string>
#include <vector>

#include "pzt/core/indices.hpp"
#include "pzt/core/signals.hpp"
#include "pzt/core/step_metrics.hpp"
#include "pzt/export/discrete.hpp"

namespace pzt {

struct VerifyOptions {
  SignalPtr scenario;    // default: the thesis' 80 V step
  double t_end_s = 1.0;  // horizon [s]
  IndexKind index = IndexKind::kIAE;
  double allowed_degradation = 0.10;  // warn above (J_discrete - J_continuous) / J_continuous
};

struct VerifyResult {
  Indices continuous, discrete;  // of e in volts
  bool has_step_info = false;
  StepInfo continuous_step, discrete_step;
  bool stable = true;
  double degradation = 0.0;              // relative change of the chosen index
  double suggested_sample_time_s = 0.0;  // when degraded or unstable: the largest Ts/2^k that holds
  std::vector<std::string> warnings;
};

VerifyResult VerifyDiscreteDesign(const DiscreteControllerDesign& design, const StageParams& plant,
                                  const VerifyOptions& options);

}  // namespace pzt

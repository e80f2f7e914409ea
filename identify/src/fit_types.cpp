#include "pzt/identify/fit_types.hpp"

#include <cmath>

#include "pzt/core/errors.hpp"

namespace pzt::identify {

LossKind ParseLossKind(const std::string& name) { return ParseName(kLossKindNames, "loss", name); }
std::string LossKindName(LossKind kind) { return NameOf(kLossKindNames, kind); }

InitialStateChoice ParseInitialStateChoice(const std::string& name) {
  return ParseName(kInitialStateChoiceNames, "--initial-state", name);
}
std::string InitialStateChoiceName(InitialStateChoice choice) {
  return NameOf(kInitialStateChoiceNames, choice);
}

void IdentifyOptions::Validate() const {
  if (!(loss_scale_m > 0 && std::isfinite(loss_scale_m)))
    ThrowViolation("IdentifyOptions::loss_scale_m", loss_scale_m, "loss_scale_m > 0");
  if (multistart < 0) ThrowViolation("IdentifyOptions::multistart", multistart, ">= 0");
  if (screening_starts < 0)
    ThrowViolation("IdentifyOptions::screening_starts", screening_starts, ">= 0");
  if (abandon_after_iterations < 0)
    ThrowViolation("IdentifyOptions::abandon_after_iterations", abandon_after_iterations, ">= 0");
  if (!(multistart_spread > 1))
    ThrowViolation("IdentifyOptions::multistart_spread", multistart_spread, "> 1");
  if (max_iterations < 0) ThrowViolation("IdentifyOptions::max_iterations", max_iterations, ">= 0");
  if (!(function_tolerance >= 0))
    ThrowViolation("IdentifyOptions::function_tolerance", function_tolerance, ">= 0");
  if (!(parameter_tolerance >= 0))
    ThrowViolation("IdentifyOptions::parameter_tolerance", parameter_tolerance, ">= 0");
  if (!(gradient_tolerance >= 0))
    ThrowViolation("IdentifyOptions::gradient_tolerance", gradient_tolerance, ">= 0");
  if (delay_search_samples < 0 || delay_search_samples > 20)
    ThrowViolation("IdentifyOptions::delay_search_samples", delay_search_samples, "0 .. 20");
  if (!(sensor_noise_m >= 0 && std::isfinite(sensor_noise_m)))
    ThrowViolation("IdentifyOptions::sensor_noise_m", sensor_noise_m, ">= 0");
  if (!(sensor_noise_bandwidth_Hz >= 0 && std::isfinite(sensor_noise_bandwidth_Hz)))
    ThrowViolation("IdentifyOptions::sensor_noise_bandwidth_Hz", sensor_noise_bandwidth_Hz, ">= 0");
  if (threads < 1) ThrowViolation("IdentifyOptions::threads", threads, ">= 1");
  model.Validate();
}

}  // namespace pzt::identify

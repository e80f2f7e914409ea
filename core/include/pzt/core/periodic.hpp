#pragma once
// Periodic steady state: the response to an input that repeats forever, predicted from one
// period of it.
//
// A test log that holds one steady-state period of a periodic input (the Noel-Schoukens
// benchmark's multisine) was recorded after the transients had died; predicting it from rest
// would add the start-up transient (4.6e-5 m on that benchmark, 350 times the model error).
// So the input is continued periodically, the model is simulated from rest over warm-up
// periods and then one more, and the last period is the prediction. The warm-up is doubled
// until the last two periods agree to within `relative_tolerance` of the output's RMS (RMS of
// their difference), which also covers memory (hysteresis) that a decaying transient leaves
// behind. The tolerance must sit above the simulation's own accuracy: 1e-5 is ~3 times the
// Bouc-Wen oscillator's at its fit tolerance.

#include <cmath>
#include <cstddef>
#include <vector>

#include "pzt/core/errors.hpp"
#include "pzt/core/scalar.hpp"

namespace pzt {

struct PeriodicOptions {
  int warmup_periods = 1;            // first try
  int max_warmup_periods = 16;       // give up (converged = false) beyond this
  double relative_tolerance = 1e-5;  // RMS change between the last two periods / output RMS
  void Validate() const {
    if (warmup_periods < 1)
      ThrowViolation("PeriodicOptions::warmup_periods", warmup_periods, "warmup_periods >= 1");
    if (max_warmup_periods < warmup_periods)
      ThrowViolation("PeriodicOptions::max_warmup_periods", max_warmup_periods,
                     "max_warmup_periods >= warmup_periods");
    if (!(relative_tolerance > 0))
      ThrowViolation("PeriodicOptions::relative_tolerance", relative_tolerance,
                     "relative_tolerance > 0");
  }
};

template <typename T>
struct PeriodicPrediction {
  std::vector<T> output;       // one period, aligned with the input period
  int warmup_periods = 0;      // used
  double period_change = 0.0;  // RMS difference between the last two periods
  double output_rms = 0.0;     // RMS of the last period
  bool converged = false;      // period_change <= relative_tolerance * output_rms
  bool simulated = false;      // false when the simulation failed
};

// simulate(samples, out) runs the model from rest on the periodically continued input over
// `samples` samples, writing out[i] (resized by the caller to samples); returns false on
// failure (divergence).
template <typename T, class SimulateFn>
PeriodicPrediction<T> PredictPeriodic(size_t period_samples, const PeriodicOptions& options,
                                      SimulateFn&& simulate) {
  options.Validate();
  PeriodicPrediction<T> result;
  std::vector<T> out;
  for (int warmup = options.warmup_periods;; warmup *= 2) {
    const size_t total = period_samples * static_cast<size_t>(warmup + 1);
    out.assign(total, T(0.0));
    result.warmup_periods = warmup;
    if (!simulate(total, out)) return result;
    double sum = 0.0, sum_sq = 0.0;
    for (size_t i = 0; i < period_samples; ++i) {
      const double last = ScalarValue(out[total - period_samples + i]);
      const double d = last - ScalarValue(out[total - 2 * period_samples + i]);
      sum += d * d;
      sum_sq += last * last;
    }
    result.period_change = std::sqrt(sum / double(period_samples));
    result.output_rms = std::sqrt(sum_sq / double(period_samples));
    result.converged = result.period_change <= options.relative_tolerance * result.output_rms;
    if (result.converged || warmup * 2 > options.max_warmup_periods) break;
  }
  result.simulated = true;
  result.output.assign(out.end() - static_cast<long>(period_samples), out.end());
  return result;
}

}  // namespace pzt

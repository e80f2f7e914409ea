#pragma once
// Step-response characteristics with the fields of MATLAB's stepinfo, and tracking-error
// statistics, from a sampled response.

#include <limits>
#include <vector>

namespace pzt {

struct StepInfoOptions {
  double rise_low = 0.1;        // rise time from this fraction of the step ...
  double rise_high = 0.9;       // ... to this one
  double settling_band = 0.02;  // settled once |y - y_final| stays within band |y_final - y0|
  // Final value; NaN uses the last sample (stepinfo's default for sampled data).
  double y_final = std::numeric_limits<double>::quiet_NaN();
  void Validate() const;
};

struct StepInfo {
  double rise_time_s = 0.0;       // rise_low -> rise_high of the step
  double rise_time_0_90_s = 0.0;  // 0 -> 90 %, the definition the thesis' rise times match
  double settling_time_s = 0.0;   // from t0 until the response stays in the band
  double settling_min = 0.0;      // min and max of y once it has risen (stepinfo)
  double settling_max = 0.0;
  double overshoot_pct = 0.0;   // 100 (peak - y_final) / |y_final - y0|, >= 0
  double undershoot_pct = 0.0;  // 100 (y0 - min) / |y_final - y0| in the step's sense, >= 0
  double peak = 0.0;            // max |y|
  double peak_time_s = 0.0;
  double y_final = 0.0;
  // reference - y at the last sample, in the unit of y; NaN when no reference was given.
  double steady_state_error = std::numeric_limits<double>::quiet_NaN();
};

// t strictly increasing, y the response; y0 = y[0]. Throws InvalidArgument for fewer than two
// samples or a zero step.
StepInfo ComputeStepInfo(const std::vector<double>& t_s, const std::vector<double>& y,
                         const StepInfoOptions& options = {},
                         double reference = std::numeric_limits<double>::quiet_NaN());

struct ErrorStats {
  double min = 0.0, max = 0.0, rms = 0.0, max_abs = 0.0;
};

// Over samples with t in [t_begin_s, t_end_s]; RMS by the trapezoidal rule in time.
ErrorStats ComputeErrorStats(const std::vector<double>& t_s, const std::vector<double>& e,
                             double t_begin_s, double t_end_s);

}  // namespace pzt

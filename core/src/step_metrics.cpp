#include "pzt/core/step_metrics.hpp"

#include <algorithm>
#include <cmath>

#include "pzt/core/errors.hpp"

namespace pzt {

void StepInfoOptions::Validate() const {
  if (!(rise_low >= 0 && rise_low < rise_high && rise_high <= 1))
    ThrowViolation("StepInfoOptions::rise_low", rise_low,
                   "0 <= rise_low < rise_high = " + std::to_string(rise_high) + " <= 1");
  if (!(settling_band > 0 && settling_band < 1))
    ThrowViolation("StepInfoOptions::settling_band", settling_band, "0 < settling_band < 1");
}

namespace {

// First time the normalised response z reaches level, interpolated; NaN if never.
double FirstCrossing(const std::vector<double>& t, const std::vector<double>& z, double level) {
  if (z[0] >= level) return t[0];
  for (size_t i = 1; i < z.size(); ++i) {
    if (z[i] >= level) {
      const double f = (level - z[i - 1]) / (z[i] - z[i - 1]);
      return t[i - 1] + f * (t[i] - t[i - 1]);
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

StepInfo ComputeStepInfo(const std::vector<double>& t, const std::vector<double>& y,
                         const StepInfoOptions& options, double reference) {
  options.Validate();
  if (t.size() != y.size() || t.size() < 2)
    throw InvalidArgument("step info needs at least two samples of equal-length t and y");
  StepInfo info;
  const double y0 = y.front();
  info.y_final = std::isnan(options.y_final) ? y.back() : options.y_final;
  const double delta = info.y_final - y0;
  if (delta == 0 || !std::isfinite(delta))
    throw InvalidArgument("step info: the response has no step (y_final == y0)");
  const double sign = delta > 0 ? 1.0 : -1.0;
  const double span = std::abs(delta);
  std::vector<double> z(y.size());
  for (size_t i = 0; i < y.size(); ++i) z[i] = sign * (y[i] - y0) / span;

  const double t_low = FirstCrossing(t, z, options.rise_low);
  const double t_high = FirstCrossing(t, z, options.rise_high);
  info.rise_time_s = t_high - t_low;
  info.rise_time_0_90_s = t_high - t.front();

  // Settling: after the last sample outside the band, interpolated to the band edge.
  info.settling_time_s = 0.0;
  for (size_t i = y.size(); i-- > 0;) {
    const double dev = std::abs(z[i] - 1.0);
    if (dev > options.settling_band) {
      if (i + 1 < y.size()) {
        const double dev_next = std::abs(z[i + 1] - 1.0);
        const double f = (dev - options.settling_band) / (dev - dev_next);
        info.settling_time_s = t[i] + f * (t[i + 1] - t[i]) - t.front();
      } else {
        info.settling_time_s = std::numeric_limits<double>::quiet_NaN();  // never settles
      }
      break;
    }
  }

  size_t i_peak = 0;
  double z_max = z[0], z_min = z[0];
  for (size_t i = 0; i < y.size(); ++i) {
    if (std::abs(y[i]) > std::abs(y[i_peak])) i_peak = i;
    z_max = std::max(z_max, z[i]);
    z_min = std::min(z_min, z[i]);
  }
  info.peak = std::abs(y[i_peak]);
  info.peak_time_s = t[i_peak];
  info.overshoot_pct = 100.0 * std::max(0.0, z_max - 1.0);
  info.undershoot_pct = 100.0 * std::max(0.0, -z_min);

  info.settling_min = info.settling_max = y.back();
  for (size_t i = 0; i < y.size(); ++i) {
    if (std::isfinite(t_high) && t[i] >= t_high) {
      info.settling_min = std::min(info.settling_min, y[i]);
      info.settling_max = std::max(info.settling_max, y[i]);
    }
  }
  if (!std::isnan(reference)) info.steady_state_error = reference - y.back();
  return info;
}

ErrorStats ComputeErrorStats(const std::vector<double>& t, const std::vector<double>& e,
                             double t_begin_s, double t_end_s) {
  if (t.size() != e.size()) throw InvalidArgument("error stats: t and e differ in length");
  ErrorStats s;
  bool any = false;
  double integral = 0.0, duration = 0.0;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] < t_begin_s || t[i] > t_end_s) continue;
    if (!any) {
      s.min = s.max = e[i];
      any = true;
    }
    s.min = std::min(s.min, e[i]);
    s.max = std::max(s.max, e[i]);
    if (i > 0 && t[i - 1] >= t_begin_s) {
      const double dt = t[i] - t[i - 1];
      integral += 0.5 * dt * (e[i] * e[i] + e[i - 1] * e[i - 1]);
      duration += dt;
    }
  }
  if (!any) throw InvalidArgument("error stats: no samples in the window");
  s.rms = duration > 0 ? std::sqrt(integral / duration) : std::abs(s.min);
  s.max_abs = std::max(std::abs(s.min), std::abs(s.max));
  return s;
}

}  // namespace pzt

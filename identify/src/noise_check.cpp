#include "noise_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "pzt/identify/diagnostics.hpp"
#include "pzt/identify/independent_noise.hpp"
#include "pzt/identify/log_prediction.hpp"
#include "pzt/identify/spectral_lines.hpp"

namespace pzt::identify {

std::vector<double> FitResidual_m(const IdentifyResult& fit, const StageLog& log, size_t index) {
  const LogFit& f = fit.logs.at(index);
  std::vector<double> nuisance = {f.offset_m, f.drift_m_per_s, f.delay_s};
  nuisance.insert(nuisance.end(), f.state0.begin(), f.state0.end());
  std::vector<double> prediction;
  try {
    prediction =
        PredictOutput(*fit.model, fit.values, log, nuisance, f.initial_state, fit.model_options);
  } catch (const std::exception&) {
    return {};
  }
  std::vector<double> residual;
  for (size_t i = log.size() - f.fitted_samples; i < log.size() && i < prediction.size(); ++i)
    residual.push_back(log.y_m[i] - prediction[i]);
  return residual;
}

void CheckIndependentNoise(const std::vector<StageLog>& logs, const IdentifyOptions& options,
                           IdentifyResult* result) {
  std::string excess;
  for (size_t l = 0; l < logs.size() && l < result->logs.size(); ++l) {
    LogFit& fit = result->logs[l];
    const double rate_Hz = 1.0 / logs[l].MedianInterval_s();
    IndependentNoise& noise = fit.independent_noise;
    const size_t first = logs[l].size() - fit.fitted_samples;
    const size_t period = InputPeriod_samples(logs[l]);
    const std::vector<double> residual = FitResidual_m(*result, logs[l], l);
    fit.spectral_lines = FindSpectralLines(residual, rate_Hz, double(period) / rate_Hz);
    noise = options.sensor_noise_m > 0
                ? UserNoise(options.sensor_noise_m, options.sensor_noise_bandwidth_Hz, rate_Hz)
                : PeriodToPeriodNoise(logs[l], first, fit.spectral_lines);
    if (noise.source == "none") continue;
    // Lines are a disturbance, neither noise nor model error: both sides without them.
    const NoiseModel without_lines =
        fit.spectral_lines.empty()
            ? fit.noise_model
            : FitNoiseModel(RemoveLines(residual, rate_Hz, fit.spectral_lines), rate_Hz);
    CompareWithResidual(without_lines, fit.fitted_samples, &noise);
    char text[300];
    if (noise.excess()) {
      std::snprintf(
          text, sizeof text,
          "%s: the residual's noise is %.3g times %s (critical %.3g): it holds %.3g m "
          "RMS beyond the noise, which is model error",
          fit.file.c_str(), noise.ratio,
          noise.source == "user" ? "the given sensor noise" : "the period-to-period noise",
          noise.critical_ratio, noise.excess_rms_m());
      excess += (excess.empty() ? "" : "; ") + std::string(text);
    } else if (noise.below()) {
      std::snprintf(text, sizeof text,
                    "%s: the residual's noise is %.3g times the given sensor noise (%.3g m): the "
                    "given number does not describe this log (another band, or a noisier "
                    "setup); the intervals use the residual's noise model",
                    fit.file.c_str(), noise.ratio, noise.rms_m);
      result->diagnostics.warnings.push_back(text);
    }
  }
  if (excess.empty()) return;
  result->diagnostics.warnings.push_back(
      excess +
      ". The parameters are not trustworthy and no intervals are reported: try the misfit "
      "test's advice (--free drift, --free delay, --multistart 10, another model)");
  if (result->uncertainty.available && !result->uncertainty.withheld)
    WithholdIntervals(&result->uncertainty,
                      "the residual is above an independent noise level (see the warning), so "
                      "intervals that assume the model right");
}

}  // namespace pzt::identify

#include "pzt/identify/diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pzt/identify/fit_types.hpp"

namespace pzt::identify {

namespace {

std::string Format(double v) {
  std::ostringstream out;
  out.precision(3);
  out << v;
  return out.str();
}

}  // namespace

// |correlation| beyond which a free delay and m are named as trading off.
constexpr double kTradeOffCorrelation = 0.95;

double RmseOverNoise(const std::vector<LogFit>& fits) {
  double sse = 0, noise2 = 0;
  for (const LogFit& f : fits) {
    const double n = double(f.fitted_samples ? f.fitted_samples : f.samples);
    sse += f.rmse_m * f.rmse_m * n;
    noise2 += f.noise_m * f.noise_m * n;
  }
  return noise2 > 0 ? std::sqrt(sse / noise2) : INFINITY;
}

bool ResidualIsWhiteNoise(const std::vector<LogFit>& fits) {
  if (!(RmseOverNoise(fits) <= kWhiteRmseOverNoise)) return false;
  return std::all_of(fits.begin(), fits.end(), [](const LogFit& f) {
    const double n = double(f.fitted_samples ? f.fitted_samples : f.samples);
    return std::abs(f.residual_lag1) <= 3.0 / std::sqrt(n);
  });
}

bool TopsAttenuated(const std::vector<LogFit>& fits) {
  return !fits.empty() && std::all_of(fits.begin(), fits.end(), [](const LogFit& f) {
    return f.noise_model.TopAttenuated();
  });
}

void WithholdIntervals(Uncertainty* u, const std::string& because) {
  u->withheld = true;
  u->message = "withheld: " + because +
               " would claim what the fit does not know; the conditional ones (" + u->message +
               ") are kept apart";
}

double RobustRmseOverNoise(const std::vector<LogFit>& fits) {
  double ss = 0, noise2 = 0;
  for (const LogFit& f : fits) {
    const double n = double(f.fitted_samples ? f.fitted_samples : f.samples);
    const double rms = f.noise_model.source == "residual" ? f.noise_model.rms : f.rmse_m;
    ss += rms * rms * n;
    noise2 += f.noise_m * f.noise_m * n;
  }
  return noise2 > 0 ? std::sqrt(ss / noise2) : INFINITY;
}

bool FarAboveTheNoise(const std::vector<LogFit>& fits) {
  return !TopsAttenuated(fits) && RobustRmseOverNoise(fits) > kLargeRmseOverNoise;
}

void WithholdUntrustedIntervals(IdentifyResult* r) {
  Uncertainty& u = r->uncertainty;
  if (!u.available || !(r->misfit.Fired() || FarAboveTheNoise(r->logs))) return;
  WithholdIntervals(&u,
                    r->misfit.Fired()
                        ? "the residual holds structure its noise model does not explain (see the "
                          "warning), so intervals that assume the model right and the minimum "
                          "global"
                        : "the fit does not explain the log(s) (RMSE " +
                              Format(RobustRmseOverNoise(r->logs)) +
                              " times the white-noise level), so intervals that assume the model "
                              "right and the minimum global");
}

double EstimateNoise_m(const std::vector<double>& r) {
  if (r.size() < 8) return 0.0;
  std::vector<double> d3(r.size() - 3);
  for (size_t i = 0; i + 3 < r.size(); ++i)
    d3[i] = std::abs(r[i + 3] - 3 * r[i + 2] + 3 * r[i + 1] - r[i]);
  std::nth_element(d3.begin(), d3.begin() + d3.size() / 2, d3.end());
  return 1.4826 * d3[d3.size() / 2] / std::sqrt(20.0);
}

double LagOneCorrelation(const std::vector<double>& r) {
  if (r.size() < 3) return 0.0;
  double mean = 0;
  for (double v : r) mean += v / r.size();
  double c0 = 0, c1 = 0;
  for (size_t i = 0; i < r.size(); ++i) {
    c0 += (r[i] - mean) * (r[i] - mean);
    if (i > 0) c1 += (r[i] - mean) * (r[i - 1] - mean);
  }
  return c0 > 0 ? c1 / c0 : 0.0;
}

Diagnostics Diagnose(const IdentifyResult& r, const ParameterSpec& spec,
                     const ModelOptions& options) {
  Diagnostics d;
  const Model& model = *r.model;
  double noise2 = 0, n = 0, dt = INFINITY;
  for (const LogFit& f : r.logs) {
    const double fitted = double(f.fitted_samples ? f.fitted_samples : f.samples);
    noise2 += f.noise_m * f.noise_m * fitted;
    n += fitted;
    dt = std::min(dt, f.sample_interval_s);
  }
  d.noise_m = std::sqrt(noise2 / n);
  d.rmse_over_noise = RmseOverNoise(r.logs);
  auto warn = [&](const std::string& w) { d.warnings.push_back(w); };

  if (!r.converged) warn("the fit did not converge (" + r.termination + ")");
  // Bounds: a parameter on its bound is the bound's answer, not the log's.
  const auto& params = model.Parameters();
  for (size_t i = 0; i < params.size(); ++i) {
    const ParameterSetting& s = spec.physical[i];
    if (!s.free) continue;
    for (double bound : {s.lower, s.upper})
      if (std::isfinite(bound) &&
          std::abs(r.values[i] - bound) <= 1e-6 * std::max(std::abs(bound), 1e-300))
        warn(params[i].name + " = " + Format(r.values[i]) +
             " is at its bound: the estimate is the bound's, not the log's");
  }
  // The integration wall: steps per sample interval are capped, and the solver cannot cross
  // the cap, so an estimate that needs (nearly) all of them may be pinned there.
  const double steps = model.FastestPole_rad_per_s(r.values) * dt / options.stability_fraction;
  if (std::isfinite(steps) && steps > 0.8 * options.max_substeps)
    warn("the estimate is at the integration wall: its fastest pole needs " + Format(steps) +
         " of the at most " + std::to_string(options.max_substeps) +
         " integration steps per sample interval, beyond which the model is not evaluated; the "
         "minimum may lie beyond it (raise ModelOptions::max_substeps, or see the pole warning)");
  std::vector<bool> free;
  for (const ParameterSetting& s : spec.physical) free.push_back(s.free);
  for (const std::string& w : model.Warnings(r.values, free, dt)) warn(w);

  // Structure in the residual beyond its noise model is model error or a local minimum.
  if (r.misfit.Fired())
    warn("the residual holds structure its noise model does not explain: " + r.misfit.Describe() +
         ". The parameters are not trustworthy and no intervals are reported (fit.json keeps "
         "the ones that assume the model right under conditional_uncertainty)");
  else if (FarAboveTheNoise(r.logs))
    warn("the RMSE is " + Format(RobustRmseOverNoise(r.logs)) +
         " times the white-noise level at the top of the band (" + Format(d.noise_m) +
         " m), which is not attenuated there: a local minimum or a model that does not describe "
         "the log, so the parameters are not trustworthy and no intervals are reported; try "
         "--multistart 10, other terms (--free delay, --free drift, --initial-state) or a "
         "longer log");
  // Intervals: where the log does not determine a parameter, say so.
  const Uncertainty& u = r.uncertainty;
  if (r.misfit.Fired() || FarAboveTheNoise(r.logs)) {
    // the warning above says why there are no intervals
  } else if (!u.available) {
    warn("no intervals: " + u.message);
  } else {
    for (size_t i = 0; i < u.names.size(); ++i) {
      const double half = 0.5 * (u.ci_high[i] - u.ci_low[i]);
      if (u.names[i].find('[') == std::string::npos && half > std::abs(u.value[i]))
        warn(u.names[i] + " is not determined by the log(s): its 95 % interval [" +
             Format(u.ci_low[i]) + ", " + Format(u.ci_high[i]) + "] is wider than its value");
    }
  }
  for (const std::string& w : DelayTradeOffWarnings(u)) warn(w);
  return d;
}

std::vector<std::string> DelayTradeOffWarnings(const Uncertainty& u) {
  std::vector<std::string> warnings;
  if (!u.available) return warnings;
  for (size_t i = 0; i < u.names.size(); ++i) {
    if (u.names[i].rfind("delay[", 0) != 0) continue;
    for (size_t j = 0; j < u.names.size(); ++j)
      if (u.names[j] == "m" && std::abs(u.correlation(i, j)) > kTradeOffCorrelation)
        warnings.push_back(
            u.names[i] + " and m trade off (correlation " + Format(u.correlation(i, j)) +
            "): the log determines a combination of the delay and the fast pole, not each, "
            "and their intervals are unreliable; fix the delay if it is known");
  }
  return warnings;
}

std::vector<std::string> ValidationWarnings(const IdentifyResult& r, const ParameterSpec& spec,
                                            const std::vector<LogFit>& validation) {
  std::vector<std::string> warnings;
  if (validation.empty() || r.logs.empty()) return warnings;
  double train = 0;
  for (const LogFit& f : r.logs) train = std::max(train, f.rmse_m);
  for (const LogFit& v : validation) {
    if (!(v.rmse_m > 1.5 * train)) continue;
    std::string w = v.file + ": validation RMSE " + Format(v.rmse_m) + " m is " +
                    Format(v.rmse_m / train) + " times the training RMSE";
    const auto names = spec.NuisanceNames();
    bool memory_free = false;
    for (size_t i = kNuisanceBase; i < names.size(); ++i)
      memory_free = memory_free || (spec.nuisance[i].free &&
                                    r.model->InitialStates()[i - kNuisanceBase].free_by_default &&
                                    r.logs.front().initial_state == InitialStateKind::kRest);
    w += memory_free ? ": the free initial memory state (h0) may be absorbing slow effects (creep, "
                       "drift) that do not carry over to other logs; compare with --fix h0=0 or "
                       "--initial-state zero-history, and choose by validation, not training RMSE"
                     : ": the model does not carry over to this log";
    warnings.push_back(w);
  }
  return warnings;
}

}  // namespace pzt::identify

#pragma once
// What a fit cannot say about itself through its RMSE: the white-noise level of the logs
// (estimated from the residual's high-frequency part; the whole band's noise is the noise
// model's, noise_model.hpp), the RMSE over that level, and the warnings a user must see before
// trusting the parameters (walls, bounds, switched-off terms, undetermined parameters,
// structure in the residual beyond its noise model: misfit.hpp). Reported in fit.json
// "diagnostics" and on stderr.

#include <string>
#include <vector>

#include "pzt/identify/fit_types.hpp"

namespace pzt::identify {

// The RMSE over the white-noise level beyond which a fit was once taken not to explain its
// logs. It no longer gates anything: coloured noise (a filter, 1/f) reads far above it with a
// right fit, and a systematic error of 46 % of the noise passes it at any length. The misfit
// test (misfit.hpp) decides; the tests use this as a plain "far above the noise".
constexpr double kTrustedRmseOverNoise = 1.1;
// Where the top of the band is not attenuated (the white-noise level applies), a residual
// more than this many times that level is withheld even when the misfit test is quiet: model
// error outside the test's families (a local minimum far from the truth) looks like coloured
// noise to a noise model fitted to it. 1/f noise, hum and quantisation of the impairment
// suite read 1.1-1.9.
constexpr double kLargeRmseOverNoise = 3.0;

// A residual indistinguishable from white noise at the noise level: the pooled RMSE at most
// kWhiteRmseOverNoise times the noise estimated from the residual, and in every log a lag-1
// correlation within 3 standard errors (3 / sqrt(fitted samples)) of 0. A local minimum leaves
// a smooth model error e on top of the noise s; its lag-1 correlation, about var(e) / (var(e) +
// s^2), shows it long before the RMSE does (1 % of excess RMSE is 0.02 of correlation, 2 standard
// errors on 10,000 samples). No other start can then fit the log better than chance, so the
// global search is not needed (docs/identify.md, "Global search").
constexpr double kWhiteRmseOverNoise = 1.05;
bool ResidualIsWhiteNoise(const std::vector<LogFit>& fits);
// Whether every log's noise model has the top of its band attenuated (NoiseModel::
// TopAttenuated): the white-noise level and ResidualIsWhiteNoise do not apply, and the misfit
// test decides whether a fit leaves only noise.
bool TopsAttenuated(const std::vector<LogFit>& fits);
// The pooled RMS of the residual the noise models were fitted to (under a robust loss, its
// outliers clipped) over the pooled white-noise level; RmseOverNoise without a noise model.
double RobustRmseOverNoise(const std::vector<LogFit>& fits);
// Whether RobustRmseOverNoise exceeds kLargeRmseOverNoise where the white-noise level applies
// (!TopsAttenuated).
bool FarAboveTheNoise(const std::vector<LogFit>& fits);

// Pooled RMSE over pooled noise estimate of fit logs (LogFit::noise_m filled); infinity when
// the noise estimate is 0.
double RmseOverNoise(const std::vector<LogFit>& fits);

// Moves the intervals out of the reported ones (Uncertainty::withheld), the message saying
// why: "withheld: <because> would claim what the fit does not know; ...".
void WithholdIntervals(Uncertainty* uncertainty, const std::string& because);
// ... when the misfit test fired (IdentifyResult::misfit).
void WithholdUntrustedIntervals(IdentifyResult* result);

// Standard deviation of white noise in `residual` from its third differences (which remove
// any model error smooth over 3 samples): 1.4826 MAD / sqrt(20), robust to outliers.
double EstimateNoise_m(const std::vector<double>& residual);

// Lag-1 autocorrelation of the residual minus its mean (0 for white noise).
double LagOneCorrelation(const std::vector<double>& residual);

// The diagnostics of a finished fit (Identify fills result.logs' noise and correlation first).
Diagnostics Diagnose(const IdentifyResult& result, const ParameterSpec& spec,
                     const ModelOptions& options);

// A free delay and the fast mechanical pole both retard the response at high frequency: the
// log determines a combination of them, and the intervals (linear in a curved valley) are
// unreliable along it. A warning per free delay correlated with m beyond 0.95 (Diagnose's; the
// delay search, delay_search.hpp, says it in its note instead: it profiles the intervals).
std::vector<std::string> DelayTradeOffWarnings(const Uncertainty& uncertainty);

// Warnings that need the validation logs: a free h0 that fits the training log but does not
// carry over, a validation RMSE far above the training one.
std::vector<std::string> ValidationWarnings(const IdentifyResult& result, const ParameterSpec& spec,
                                            const std::vector<LogFit>& validation);

}  // namespace pzt::identify

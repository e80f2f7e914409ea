#pragma once
// The noise model of a fit (docs/identify.md, "Noise model"): the level and colour of a log's
// noise over its whole band, as an autoregressive (AR) process fitted to the fit's residual by
// Burg's method, its order chosen by Akaike's criterion. Real sensors' noise is coloured (an
// anti-alias or decimation filter, 1/f, hum): a white-noise level from the residual's third
// differences sees only the top of the band (10 nm of 1 kHz-filtered noise reads as 0.95 nm),
// so a fit that explains its log looked like one that does not. The AR model's whitening
// filter makes the residual white for the misfit test (misfit.hpp), and its covariance gives
// intervals that hold under correlated noise (uncertainty.hpp).

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace pzt::identify {

struct NoiseModel {
  // "residual": fitted to the fit's residual; "none": no residual to fit (too short).
  std::string source = "none";
  // e_t + sum_k a[k-1] e_{t-k} = w_t, w white with standard deviation innovation_rms.
  std::vector<double> ar;
  double innovation_rms = 0.0;
  double rms = 0.0;  // of the process (the residual's RMS about its mean)
  // Spectral density at zero frequency over that of white noise of the same RMS: 1 for white
  // noise, above 1 for noise concentrated at low frequency (sqrt: the amplitude ratio).
  double low_frequency_ratio = 1.0;
  double rate_Hz = 0.0;
  // Equivalent noise bandwidth: rms^2 over the one-sided density at 0 (rate / 2 for white).
  double bandwidth_Hz() const { return 0.5 * rate_Hz / low_frequency_ratio; }
  int order() const { return static_cast<int>(ar.size()); }
  // The spectral density at f_Hz over white noise's of the same RMS (1 for white noise).
  double DensityRatio(double f_Hz) const;
  // The density at the top of the band (the Nyquist frequency) below kAttenuatedTop of the
  // density at a tenth of the rate: an anti-alias or decimation filter, under which a
  // white-noise level from the residual's highest frequencies reads low.
  bool TopAttenuated() const;
  // "AR(4) fitted to the residual: 10 nm RMS, bandwidth 1.2 kHz (white: 5 kHz)" (units: metres
  // when unit_to_m converts the model's units to metres).
  std::string Describe(double unit_to_m) const;
};

constexpr double kAttenuatedTop = 0.5;

// At most this AR order (and at most samples / 50).
constexpr int kMaxNoiseOrder = 100;

// Fits the noise model to x (the residual of the fitted samples) sampled at rate_Hz.
NoiseModel FitNoiseModel(const std::vector<double>& x, double rate_Hz,
                         int max_order = kMaxNoiseOrder);

// The whitening filter applied to each column of x (rows: time): w_t = x_t + sum_k a_k x_{t-k},
// the first rows with the available lags only; divided by innovation_rms, so that noise of
// the model becomes white of unit variance.
Eigen::MatrixXd Whiten(const NoiseModel& model, const Eigen::MatrixXd& x);

// J' Sigma J for the model's covariance Sigma of the rows of J: sigma_w^2 (A^-T J)' (A^-T J),
// A the whitening filter as a lower-triangular Toeplitz matrix (the inverse filter run
// backwards in time).
Eigen::MatrixXd CovarianceSandwich(const NoiseModel& model, const Eigen::MatrixXd& jacobian);

// What J' Sigma J under a noise model fitted to a least-squares fit's residual misses. The fit
// takes the noise's components along its Jacobian out of the residual (p of the N degrees of
// freedom), and they are where the sandwich weighs the spectrum: at frequency w the residual's
// expected density is S(w) (1 - h(w)), h the fit's leverage density there (the projection's
// diagonal in the Fourier basis; its mean p / N). An AR(K) model resolves the spectrum to
// about K lags, so it reads S (1 - h_K), h_K the leverage smoothed to those lags: h_K(w) =
// sum_{|k| <= K} eta_k cos(k w), eta_k = tr(C G_k) / N. The correction puts the depletion
// back: the density S h_K / (1 - h_K) as a covariance d_k, and returns sum_k d_k G_k (the
// meat's share; for white noise, K = 0, it is the meat times p / (N - p), the classical
// degrees-of-freedom correction). lagged_gram[k] = G_k = sum_t J_t' J_{t+k} of this log's
// Jacobian rows (k = 0 .. L, L >= the model's order), jtj_inverse the whole fit's (J' J)^-1
// (over every log: the leverage is the fit's), samples N; the model's units are the meat's.
Eigen::MatrixXd DepletionMeat(const NoiseModel& model,
                              const std::vector<Eigen::MatrixXd>& lagged_gram,
                              const Eigen::MatrixXd& jtj_inverse, size_t samples);
// The lags DepletionMeat needs of G_k under a model of this order: the model's own plus the
// spread of the depletion's covariance beyond them.
int DepletionLags(int order);

}  // namespace pzt::identify

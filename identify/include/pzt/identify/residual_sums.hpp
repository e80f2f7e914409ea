#pragma once
// The residual check of one log, sample by sample (docs/identify.md, "Long logs"): the noise
// model of the intervals (noise_model.hpp), the sandwich's J' Sigma J under it
// (uncertainty.hpp), and the sums the misfit test needs (misfit.hpp). The residual is held
// (a double per sample: the noise models are fitted to it); the Jacobian rows stream through
// the whitening filters in chunks and leave only sums, so the check's memory is that of the
// residual, not of a per-sample Jacobian (2.4 KB per sample before).

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "pzt/identify/noise_model.hpp"

namespace pzt::identify {

// The misfit test's data of one log: the Gram matrix of the whitened columns [J F C r] over
// the rows with every lag of the test's noise model (J: the cost's Jacobian, the free
// coordinates as columns; F: the regressor families; C: low cosines; r: the residual).
struct MisfitSums {
  std::string log;
  std::vector<bool> physical;  // per Jacobian column: a model parameter (not a nuisance one)
  bool robust_loss = false;    // spikes are down-weighted: not counted as a misfit
  NoiseModel noise;            // the test's (residual without its families' part)
  Eigen::MatrixXd gram;
  double rows = 0;      // whitened rows summed into gram
  double outliers = 0;  // whitened residual samples beyond 6 robust standard deviations
  bool tested = false;  // long enough (100 samples) and a noise model to whiten by
};

// The families' and cosines' columns in MisfitSums::gram, after the Jacobian's.
struct FamilyColumns {
  std::string kind;  // "slow", "creep", "delay", "input"
  int first, count;  // offset from the Jacobian's last column
};
const std::vector<FamilyColumns>& MisfitFamilies();

// The pseudo-inverse of a symmetric positive semi-definite matrix (eigenvalues below 1e-9 of
// the largest dropped), and its rank.
std::pair<Eigen::MatrixXd, int> PseudoInverse(const Eigen::MatrixXd& gram);
constexpr int kFamilyColumns = 12;  // the four families
constexpr int kCosineColumns = 21;  // cosines of 4 to 24 half-periods over the log

class ResidualSums {
 public:
  // The log's fitted samples: n times, inputs and predictions (pointers into arrays the caller
  // keeps until Finish) and the residual in the cost's units. physical: per Jacobian column.
  ResidualSums(std::string log, std::vector<double> residual, const double* t_s, const double* u,
               const double* prediction, double rate_Hz, std::vector<bool> physical,
               bool robust_loss);
  // The noise model fitted to the residual (the intervals').
  const NoiseModel& noise() const { return noise_; }
  // The next fitted sample's Jacobian row (physical.size() entries), in time order.
  void Add(const double* jacobian_row);
  // After every sample's row: J' Sigma J under noise() (the sandwich's meat).
  Eigen::MatrixXd Meat();
  // After every sample's row: the misfit test's sums.
  MisfitSums Misfit();
  // After Meat(): G_k = sum_t J_t' J_{t+k} for k = 0 .. DepletionLags(noise().order()), G_0
  // the log's J' J (for DepletionMeat, noise_model.hpp).
  const std::vector<Eigen::MatrixXd>& LaggedGram() const { return lagged_; }

 private:
  // Sample i's families (normalised once their scales are known), then its cosines if asked;
  // called for i = 0, 1, ... in turn (the creep family is a recursive filter).
  void Regressors(size_t i, double* out, bool cosines);
  void Flush();
  std::string log_;
  std::vector<double> r_;
  const double *t_, *u_, *y_;
  size_t n_;
  std::vector<bool> physical_;
  bool robust_;
  NoiseModel noise_, test_noise_;
  int p_;  // Jacobian columns
  double ymean_ = 0, umean_ = 0;
  std::vector<double> scale_;  // families' column scales (1 / RMS)
  double low_[3] = {0, 0, 0};  // the creep family's low-pass states
  size_t next_ = 0;            // samples added
  // Rows of [J F C r] not yet summed, below test_noise_'s order of earlier rows (its lags);
  // the forward-filtered Jacobian rows of the sandwich likewise under noise_'s order.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> raw_, z_;
  int raw_rows_ = 0, z_rows_ = 0, z_summed_ = 0;
  Eigen::MatrixXd gram_, meat_;
  // The Jacobian's rows not yet summed into lagged_, below its last lags' rows.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> j_;
  int j_rows_ = 0, j_summed_ = 0;
  std::vector<Eigen::MatrixXd> lagged_;
  double whitened_rows_ = 0;
  double outliers_ = 0;
};

}  // namespace pzt::identify

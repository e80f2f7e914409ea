#pragma once
// The misfit test of a fit (docs/identify.md, "Misfit test"): whether the residual holds
// structure its noise model (noise_model.hpp) does not explain, in the directions the usual
// unmodelled effects take. Each family of regressors (slow: drift- or thermal-like; creep:
// the output moving on after the input; delay: the prediction's derivatives; input: powers of
// the input and prediction, which a local minimum or missing dynamics leaves) is added to the
// fit's own Jacobian in the whitened least-squares problem, and the drop in the whitened
// residual sum of squares is a score test, chi-square with the family's rank under the
// hypothesis that the model is right and the noise is the model's. Its power grows with the
// number of samples, where a fixed RMSE / noise gate tolerated a systematic error of 46 % of
// the noise at any length. Spikes are counted on the whitened residual.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "pzt/identify/noise_model.hpp"

namespace pzt::identify {

struct MisfitFinding {
  std::string log;         // the log's file
  std::string kind;        // "slow", "creep", "delay", "input", "combined" (all four), "outliers"
  double statistic = 0.0;  // chi-square (outliers: the count)
  int dof = 0;
  double threshold = 0.0;  // the statistic's critical value at the test's level
  bool fired = false;
  // With the family in the fit, the largest move of a model parameter, in its standard errors.
  double parameter_shift = 0.0;
};

struct MisfitReport {
  std::vector<MisfitFinding> findings;  // every test, fired or not
  bool Fired() const;
  // The fired findings, what kind of structure they are and what to do:
  // "slow structure, drift- or thermal-like (chi^2 412 on 3 dof, critical 20.1): try --free
  // drift; ...". Empty when none fired.
  std::string Describe() const;
};

// The test's false-alarm rate per log, split evenly over the families (Bonferroni).
constexpr double kMisfitLevel = 1e-3;
// A family fires when it is significant and would move a model parameter by more than this
// many standard errors: structure too small to move the parameters does not make them wrong.
constexpr double kMaxShift = 3.0;

struct MisfitSums;  // residual_sums.hpp

// The test on each log's sums (ResidualSums, which streams a log's samples through the
// whitening filter).
MisfitReport TestMisfit(const std::vector<MisfitSums>& logs);

// The per-log data of the test held whole, on the fitted samples only (rows: time): the same
// test, its rows fed to ResidualSums.
struct MisfitInput {
  std::string log;
  const Eigen::MatrixXd* jacobian;  // of the cost's residuals, the free coordinates as columns
  const Eigen::VectorXd* residual;  // the cost's residuals
  std::vector<double> t_s, u, prediction;  // the samples' time, input and fitted output
  NoiseModel noise;                        // its rate_Hz: the samples'
  std::vector<bool> physical;  // per Jacobian column: a model parameter (not a nuisance one)
  bool robust_loss = false;    // spikes are down-weighted: not counted as a misfit
};

MisfitReport TestMisfit(const std::vector<MisfitInput>& logs);

// The upper quantile of the chi-square distribution with dof degrees of freedom at tail
// probability alpha (Wilson-Hilferty: within 1 % of the exact value for dof >= 1 and
// alpha >= 1e-6).
double ChiSquareQuantile(int dof, double alpha);

}  // namespace pzt::identify

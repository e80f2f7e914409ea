#pragma once
// Standard errors, 95 % intervals and correlations of the free parameters from the Jacobian at
// the solution (its SVD, in the free coordinates' order). With white noise the covariance is the
// Jacobian's (J' J)^-1 scaled by the residual variance 2 cost / (N - p). With the noise models of
// the logs (noise_model.hpp), it is the sandwich (J' J)^-1 J' Sigma J (J' J)^-1, Sigma the noise
// models' covariance: least squares under correlated noise has that covariance, and N samples
// of noise concentrated where the Jacobian is (low frequency) carry the information of far
// fewer. Without this, 1 kHz-filtered noise or 1/f noise gives intervals several times too
// tight.

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pzt/identify/model.hpp"
#include "pzt/identify/noise_model.hpp"

namespace ceres {
class Problem;
}

namespace pzt::identify {

struct Uncertainty {
  // False when the Jacobian is rank-deficient (a flat direction: the free parameters are not
  // all identifiable from these logs) or the covariance failed; message says which.
  bool available = false;
  // Computed but not to be reported as intervals: the fit does not explain its logs
  // (diagnostics.hpp, WithholdUntrustedIntervals); they hold only if the model and the minimum
  // are right.
  bool withheld = false;
  bool Reported() const { return available && !withheld; }
  std::string message;
  std::vector<std::string> names;  // free parameters, in the order of the matrices
  // The widening for correlated noise: the largest ratio, over the model's free parameters, of
  // the standard error under the noise models to the white-noise one (1 without them).
  double std_error_factor = 1.0;
  std::vector<double> value, std_error, ci_low, ci_high;
  Eigen::MatrixXd correlation;
  // Simultaneous 95 % intervals over the family of the model's free parameters (not the
  // nuisance ones): Bonferroni, each interval at level 1 - 0.05 / family, i.e. theta +-
  // simultaneous_z sigma (2.64 sigma for six parameters). All of them contain the truth with
  // probability >= 95 % whatever the correlations, where each marginal ci95 does so alone.
  // NaN for the nuisance parameters. (The projection of the chi-square ellipsoid would hold
  // as well, but at sqrt(chi2_0.95(6)) = 3.55 sigma it is wider for every family size here.)
  int simultaneous_family = 0;
  double simultaneous_z = std::nan("");
  std::vector<double> simultaneous_low, simultaneous_high;
  // The model's identifiable combinations (Model::Identifiable), with standard errors (NaN
  // when the covariance is not available).
  // Their 95 % intervals, marginal and simultaneous (log-symmetric from the standard error, or
  // the profiled parameter's ends mapped through when the combination has one free parameter).
  struct CombinationValue {
    std::string name, unit;
    double value = 0.0, std_error = 0.0;
    double ci_low = std::nan(""), ci_high = std::nan("");
    double simultaneous_low = std::nan(""), simultaneous_high = std::nan("");
  };
  std::vector<CombinationValue> combinations;
  const CombinationValue* Combination(const std::string& name) const;
  // For profiling (profile_intervals.hpp): the covariance of the free coordinates in solver
  // coordinates (the sandwich under the noise models), and residual_variance, 2 cost / (N - p)
  // times std_error_factor^2 (in the cost's units, um^2): the profile's threshold is widened
  // as the intervals are.
  Eigen::MatrixXd solver_covariance;
  double residual_variance = 0.0;
  // Per free parameter: whether its interval ends are the profile likelihood's, not the
  // Jacobian's.
  std::vector<bool> profiled;
};

// The standard normal quantile: Phi^-1(p) for 0 < p < 1.
double NormalQuantile(double p);
// The Bonferroni multiplier for `family` simultaneous two-sided intervals of joint level
// `level`: Phi^-1(1 - (1 - level) / (2 family)); 1.96 for one interval at 95 %.
double BonferroniZ(int family, double level = 0.95);

// One free parameter in solver coordinates: block, index, name, physical value, whether the
// solver sees its logarithm, and its unit factor (physical = internal * factor when linear).
struct FreeCoordinate {
  const double* block;
  int index;
  std::string name;
  double value;
  bool logarithmic;
  double unit_factor;
};

// Per residual block of the problem (one per log, in the order added): the Jacobian of its
// residuals from row first_row[b] on (columns: the free coordinates, in solver coordinates)
// and those residuals. Throws std::runtime_error when Ceres cannot evaluate the problem.
struct BlockEvaluation {
  Eigen::MatrixXd jacobian;
  Eigen::VectorXd residual;
};
std::vector<BlockEvaluation> EvaluateBlocks(ceres::Problem& problem,
                                            const std::vector<FreeCoordinate>& free,
                                            const std::vector<size_t>& first_row);

// samples: residual count; cost: Ceres' final cost. ci95 of a logarithmic parameter is
// exp(theta +- 1.96 sigma): asymmetric and positive. physical_block: the model's parameters in
// solver coordinates, for the combinations. meat: J' Sigma J of the residuals under the logs'
// noise models (ResidualSums::Meat summed over the logs), for the sandwich (null: white noise).
Uncertainty ComputeUncertainty(ceres::Problem& problem, const std::vector<FreeCoordinate>& free,
                               size_t samples, double cost, const Model& model,
                               const double* physical_block, const Eigen::MatrixXd* meat = nullptr);

}  // namespace pzt::identify

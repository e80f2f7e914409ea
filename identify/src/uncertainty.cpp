#include "pzt/identify/uncertainty.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <ceres/ceres.h>
#include <Eigen/SVD>

namespace pzt::identify {

namespace {

int ParameterIndex(const Model& model, const std::string& name) {
  const auto& params = model.Parameters();
  for (size_t i = 0; i < params.size(); ++i)
    if (params[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace

double NormalQuantile(double p) {
  if (!(p > 0 && p < 1)) return std::nan("");
  // Bisection on Phi(x) = erfc(-x / sqrt 2) / 2, monotone: exact to the last bits in 200 halvings.
  double lo = -40, hi = 40;
  for (int i = 0; i < 200 && hi - lo > 1e-15 * std::max(1.0, std::abs(lo)); ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double BonferroniZ(int family, double level) {
  return NormalQuantile(1.0 - (1.0 - level) / (2.0 * std::max(family, 1)));
}

const Uncertainty::CombinationValue* Uncertainty::Combination(const std::string& name) const {
  for (const CombinationValue& c : combinations)
    if (c.name == name) return &c;
  return nullptr;
}

std::vector<BlockEvaluation> EvaluateBlocks(ceres::Problem& problem,
                                            const std::vector<FreeCoordinate>& free,
                                            const std::vector<size_t>& first_row) {
  ceres::Problem::EvaluateOptions options;
  for (const FreeCoordinate& c : free)
    if (std::find(options.parameter_blocks.begin(), options.parameter_blocks.end(), c.block) ==
        options.parameter_blocks.end())
      options.parameter_blocks.push_back(const_cast<double*>(c.block));
  problem.GetResidualBlocks(&options.residual_blocks);
  std::vector<double> residuals;
  ceres::CRSMatrix jacobian;
  if (!problem.Evaluate(options, nullptr, &residuals, nullptr, &jacobian) ||
      jacobian.num_cols != static_cast<int>(free.size()))
    throw std::runtime_error("EvaluateBlocks: the Jacobian cannot be evaluated at the solution");
  std::vector<BlockEvaluation> blocks;
  int row = 0;
  for (size_t b = 0; b < options.residual_blocks.size(); ++b) {
    const int rows =
        problem.GetCostFunctionForResidualBlock(options.residual_blocks[b])->num_residuals();
    const int first = std::min(rows, static_cast<int>(b < first_row.size() ? first_row[b] : 0));
    BlockEvaluation e;
    e.jacobian = Eigen::MatrixXd::Zero(rows - first, jacobian.num_cols);
    e.residual.resize(rows - first);
    for (int i = first; i < rows; ++i) {
      const int r = row + i;
      e.residual(i - first) = residuals[r];
      for (int k = jacobian.rows[r]; k < jacobian.rows[r + 1]; ++k)
        e.jacobian(i - first, jacobian.cols[k]) = jacobian.values[k];
    }
    row += rows;
    blocks.push_back(std::move(e));
  }
  return blocks;
}

Uncertainty ComputeUncertainty(ceres::Problem& problem, const std::vector<FreeCoordinate>& free,
                               size_t samples, double cost, const Model& model,
                               const double* physical_block, const Eigen::MatrixXd* meat) {
  Uncertainty u;
  for (const FreeCoordinate& c : free) {
    u.names.push_back(c.name);
    u.value.push_back(c.value);
  }
  // Products of powers of positive parameters: sums of logarithms in solver coordinates.
  for (const Combination& c : model.Identifiable()) {
    double log_value = 0;
    for (const auto& [name, power] : c.powers)
      log_value += power * physical_block[ParameterIndex(model, name)];
    u.combinations.push_back({c.name, c.unit, std::exp(log_value), std::nan("")});
  }
  const size_t p = free.size();
  if (samples <= p) {
    u.message = "no more samples than free parameters: no residual variance to scale by";
    return u;
  }
  // (J' J)^-1 of the free coordinates by the SVD of the problem's Jacobian (a few rows per log
  // when reduced), its columns in the free coordinates' order: as ceres::Covariance's DENSE_SVD
  // (rank-deficient when the smallest singular value is below sqrt(1e-14) of the largest),
  // which orders its columns by the parameter blocks' addresses, so that its last digits moved
  // with the heap's layout; these do not.
  ceres::Problem::EvaluateOptions evaluate;
  for (const FreeCoordinate& c : free)
    if (std::find(evaluate.parameter_blocks.begin(), evaluate.parameter_blocks.end(), c.block) ==
        evaluate.parameter_blocks.end())
      evaluate.parameter_blocks.push_back(const_cast<double*>(c.block));
  ceres::CRSMatrix crs;
  Eigen::MatrixXd jacobian;
  if (problem.Evaluate(evaluate, nullptr, nullptr, nullptr, &crs) &&
      crs.num_cols == static_cast<int>(p)) {
    jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
    for (int r = 0; r < crs.num_rows; ++r)
      for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) jacobian(r, crs.cols[k]) = crs.values[k];
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jacobian, Eigen::ComputeThinV);
  const Eigen::VectorXd& singular = svd.singularValues();
  if (jacobian.rows() < static_cast<long>(p) || !jacobian.allFinite() ||
      !(singular(long(p) - 1) >= std::sqrt(1e-14) * singular(0))) {
    u.message =
        "rank-deficient Jacobian (reciprocal condition number below 1e-14): the free parameters "
        "are not all identifiable from these logs, so no standard errors are given; fix some "
        "of them";
    return u;
  }
  // Internal covariance of the free coordinates: (J' J)^-1 times the residual variance, or
  // the sandwich under the noise models.
  const double white_sigma2 = 2.0 * cost / double(samples - p);
  Eigen::MatrixXd c = svd.matrixV() * singular.array().square().inverse().matrix().asDiagonal() *
                      svd.matrixV().transpose();
  double inflation = 1.0;
  if (meat) {
    const Eigen::MatrixXd sandwich = c * *meat * c;
    for (size_t i = 0; i < p; ++i)
      if (free[i].block == physical_block && c(i, i) > 0)
        inflation = std::max(inflation, sandwich(i, i) / (white_sigma2 * c(i, i)));
    c = sandwich;
  } else {
    c *= white_sigma2;
  }
  u.std_error_factor = std::sqrt(inflation);
  const double sigma2 = inflation * white_sigma2;
  u.correlation.resize(p, p);
  for (const FreeCoordinate& f : free) u.simultaneous_family += f.block == physical_block;
  u.simultaneous_z = BonferroniZ(u.simultaneous_family);
  // theta +- z sigma in solver coordinates: exp(theta +- z sigma) for a logarithmic parameter.
  auto interval = [](const FreeCoordinate& f, double s, double z) -> std::pair<double, double> {
    if (f.logarithmic) return {f.value * std::exp(-z * s), f.value * std::exp(z * s)};
    return {f.value - z * f.unit_factor * s, f.value + z * f.unit_factor * s};
  };
  for (size_t i = 0; i < p; ++i) {
    const double s = std::sqrt(std::max(c(i, i), 0.0));
    const FreeCoordinate& f = free[i];
    u.std_error.push_back((f.logarithmic ? f.value : f.unit_factor) * s);
    const auto [low, high] = interval(f, s, 1.96);
    u.ci_low.push_back(low);
    u.ci_high.push_back(high);
    const bool in_family = f.block == physical_block;
    const auto [sim_low, sim_high] = interval(f, s, in_family ? u.simultaneous_z : std::nan(""));
    u.simultaneous_low.push_back(sim_low);
    u.simultaneous_high.push_back(sim_high);
    for (size_t j = 0; j < p; ++j)
      u.correlation(i, j) = c(i, j) / std::sqrt(std::max(c(i, i) * c(j, j), 1e-300));
  }
  // Combinations: the variance of sum_i power_i log p_i from the covariance of the free ones.
  auto index_of = [&](int physical) -> int {
    for (size_t i = 0; i < p; ++i)
      if (free[i].block == physical_block && free[i].index == physical) return static_cast<int>(i);
    return -1;
  };
  for (size_t k = 0; k < model.Identifiable().size(); ++k) {
    const auto& powers = model.Identifiable()[k].powers;
    double variance = 0;
    for (const auto& [a, pa] : powers)
      for (const auto& [b, pb] : powers) {
        const int ia = index_of(ParameterIndex(model, a)), ib = index_of(ParameterIndex(model, b));
        if (ia >= 0 && ib >= 0) variance += pa * pb * c(ia, ib);
      }
    Uncertainty::CombinationValue& combination = u.combinations[k];
    const double s = std::sqrt(std::max(variance, 0.0));  // of the logarithm
    combination.std_error = combination.value * s;
    combination.ci_low = combination.value * std::exp(-1.96 * s);
    combination.ci_high = combination.value * std::exp(1.96 * s);
    combination.simultaneous_low = combination.value * std::exp(-u.simultaneous_z * s);
    combination.simultaneous_high = combination.value * std::exp(u.simultaneous_z * s);
  }
  u.solver_covariance = c;
  u.residual_variance = sigma2;
  u.profiled.assign(p, false);
  u.available = true;
  if (meat) {
    char widened[400];
    std::snprintf(widened, sizeof widened,
                  "from the Jacobian at the solution under the logs' noise models (the sandwich "
                  "(J'J)^-1 J' Sigma J (J'J)^-1 of least squares under correlated noise, with the "
                  "noise the fit took out of the residual put back): up to "
                  "%.3g times the white-noise standard errors",
                  u.std_error_factor);
    u.message = widened;
  } else {
    u.message = "from the Jacobian at the solution, scaled by the residual variance";
  }
  return u;
}

}  // namespace pzt::identify

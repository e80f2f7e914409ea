#include "pzt/identify/uncertainty.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <ceres/ceres.h>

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

Uncertainty ComputeUncertainty(ceres::Problem& problem, const std::vector<FreeCoordinate>& free,
                               size_t samples, double cost, const Model& model,
                               const double* physical_block, double residual_lag1) {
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
  std::vector<const double*> blocks;
  for (const FreeCoordinate& c : free)
    if (std::find(blocks.begin(), blocks.end(), c.block) == blocks.end()) blocks.push_back(c.block);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (size_t i = 0; i < blocks.size(); ++i)
    for (size_t j = i; j < blocks.size(); ++j) pairs.emplace_back(blocks[i], blocks[j]);

  ceres::Covariance::Options options;
  options.algorithm_type = ceres::DENSE_SVD;  // small problems; reports rank deficiency
  ceres::Covariance covariance(options);
  if (!covariance.Compute(pairs, &problem)) {
    u.message =
        "rank-deficient Jacobian (reciprocal condition number below 1e-14): the free parameters "
        "are not all identifiable from these logs, so no standard errors are given; fix some "
        "of them";
    return u;
  }
  // Internal covariance of the free coordinates, times the residual variance and the widening
  // for a correlated residual (rho capped at 0.998: at most about 31 times wider).
  const double rho = std::clamp(residual_lag1, 0.0, 0.998);
  const double inflation = (1 + rho) / (1 - rho);
  u.std_error_factor = std::sqrt(inflation);
  const double sigma2 = inflation * 2.0 * cost / double(samples - p);
  Eigen::MatrixXd c(p, p);
  for (size_t i = 0; i < p; ++i) {
    for (size_t j = 0; j < p; ++j) {
      const double* a = free[i].block;
      const double* b = free[j].block;
      const int na = problem.ParameterBlockSize(a), nb = problem.ParameterBlockSize(b);
      std::vector<double> buffer(na * nb);
      covariance.GetCovarianceBlock(a, b, buffer.data());
      c(i, j) = sigma2 * buffer[free[i].index * nb + free[j].index];
    }
  }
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
  u.message = "from the Jacobian at the solution, scaled by the residual variance";
  if (u.std_error_factor > 1.05) {
    char widened[200];
    std::snprintf(widened, sizeof widened,
                  " and widened %.3g times for a residual correlated from sample to sample "
                  "(lag-1 correlation %.3g)",
                  u.std_error_factor, rho);
    u.message += widened;
  }
  return u;
}

}  // namespace pzt::identify

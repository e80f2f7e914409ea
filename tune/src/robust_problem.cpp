#include "pzt/tune/robust_problem.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "pzt/core/errors.hpp"
#include "pzt/core/named_values.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/parse.hpp"

namespace pzt::tune {

namespace {

// The solver's coordinates of the stage's parameters (identify's piezo-stage model): log p for
// the positive ones, p for gamma.
bool Logarithmic(const std::string& name) { return name != "gamma"; }

// Uniform in (0, 1] from 53 random bits, the same on every platform.
double Uniform(std::mt19937_64& rng) {
  return (static_cast<double>(rng() >> 11) + 1.0) * (1.0 / 9007199254740992.0);
}

double Quantile(const std::vector<double>& sorted, double q) {
  const double at = q * static_cast<double>(sorted.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(at));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (at - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace

double StandardNormal(std::mt19937_64& rng) {
  const double r = std::sqrt(-2.0 * std::log(Uniform(rng)));
  return r * std::cos(2.0 * M_PI * Uniform(rng));
}

PlantDistribution PlantDistribution::FromFitJson(const nlohmann::json& fit,
                                                 const std::string& file) {
  PlantDistribution d;
  d.nominal = StageFromJson(fit, file);
  const auto missing = [&](const std::string& what) {
    return InputError(file, 0, what,
                      "--robust needs the fit's uncertainty (std_error, correlation and "
                      "correlation_order of `pzt identify`'s fit.json); " +
                          what + " is missing or null");
  };
  // A fit that does not explain its log withholds its intervals and keeps the ones that assume
  // the model right apart; the draw then uses those, and says so (conditional).
  const bool withheld = fit.contains("std_error") && fit.at("std_error").is_null() &&
                        fit.contains("conditional_uncertainty") &&
                        fit.at("conditional_uncertainty").is_object();
  const nlohmann::json& source = withheld ? fit.at("conditional_uncertainty") : fit;
  d.conditional = withheld;
  for (const char* key : {"std_error", "correlation"})
    if (!source.contains(key) || source.at(key).is_null()) throw missing(key);
  if (!fit.contains("correlation_order") || fit.at("correlation_order").is_null())
    throw missing("correlation_order");
  const nlohmann::json& order = fit.at("correlation_order");
  const nlohmann::json& rows = source.at("correlation");
  const nlohmann::json& errors = source.at("std_error");
  if (!order.is_array() || !rows.is_array() || rows.size() != order.size())
    throw InputError(file, 0, "correlation", "must be a square matrix over correlation_order");
  std::vector<size_t> kept;
  const auto& stage = StageParameterNames();
  for (size_t i = 0; i < order.size(); ++i) {
    const std::string name = order.at(i).is_string() ? order.at(i).get<std::string>() : "";
    if (name == "n" || std::find(stage.begin(), stage.end(), name) == stage.end()) continue;
    if (!errors.contains(name) || !errors.at(name).is_number())
      throw InputError(file, 0, "std_error." + name, "missing or not a number");
    kept.push_back(i);
    d.names.push_back(name);
    d.std_error.push_back(errors.at(name).get<double>());
  }
  if (d.names.empty())
    throw InputError(file, 0, "correlation_order", "names no free stage parameter");
  d.correlation.resize(kept.size(), kept.size());
  for (size_t i = 0; i < kept.size(); ++i) {
    const nlohmann::json& row = rows.at(kept[i]);
    if (!row.is_array() || row.size() != order.size())
      throw InputError(file, 0, "correlation[" + std::to_string(kept[i]) + "]",
                       "must have " + std::to_string(order.size()) + " entries");
    for (size_t k = 0; k < kept.size(); ++k) {
      if (!row.at(kept[k]).is_number())
        throw InputError(file, 0, "correlation[" + std::to_string(kept[i]) + "]", "not a number");
      d.correlation(i, k) = row.at(kept[k]).get<double>();
    }
  }
  try {
    d.Validate();
  } catch (const InvalidArgument& e) {
    throw InputError(file, 0, "std_error", e.what());
  }
  return d;
}

void PlantDistribution::Validate() const {
  pzt::Validate(nominal);
  const Eigen::Index n = static_cast<Eigen::Index>(names.size());
  if (std_error.size() != names.size() || correlation.rows() != n || correlation.cols() != n)
    ThrowViolation("PlantDistribution sizes", std_error.size(), "== names.size()");
  for (size_t i = 0; i < names.size(); ++i) {
    if (!(std_error[i] >= 0 && std::isfinite(std_error[i])))
      ThrowViolation("std_error of " + names[i], std_error[i], "finite and >= 0");
    if (Logarithmic(names[i]) && !(GetStageParameter(nominal, names[i]) > 0))
      ThrowViolation(names[i], GetStageParameter(nominal, names[i]), "> 0");
  }
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index k = 0; k < n; ++k)
      if (!(std::abs(correlation(i, k) - correlation(k, i)) < 1e-9 &&
            std::abs(correlation(i, k)) <= 1.0 + 1e-9))
        ThrowViolation("correlation(" + std::to_string(i) + ", " + std::to_string(k) + ")",
                       correlation(i, k), "symmetric, in [-1, 1]");
}

std::vector<StageParams> PlantDistribution::Draw(int count, std::uint64_t seed) const {
  // z = V sqrt(max(Lambda, 0)) xi: a correlation matrix of a rank-deficient fit may have
  // eigenvalues a little below zero.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(correlation);
  const Eigen::MatrixXd root =
      eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  std::mt19937_64 rng(seed);
  std::vector<StageParams> plants;
  const Eigen::Index n = static_cast<Eigen::Index>(names.size());
  for (int attempts = 0; static_cast<int>(plants.size()) < count; ++attempts) {
    if (attempts > 100 * count + 100)
      throw InvalidArgument(
          "--robust: the fit's distribution gives almost no valid stage (beta + gamma > 0)");
    Eigen::VectorXd xi(n);
    for (Eigen::Index i = 0; i < n; ++i) xi[i] = StandardNormal(rng);
    const Eigen::VectorXd z = root * xi;
    StageParams p = nominal;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double value = GetStageParameter(nominal, names[i]);
      const double drawn = Logarithmic(names[i]) ? value * std::exp(std_error[i] / value * z[i])
                                                 : value + std_error[i] * z[i];
      SetStageParameter(p, names[i], drawn);
    }
    try {
      pzt::Validate(p);
    } catch (const InvalidArgument&) {
      continue;  // not a stage: drawn again
    }
    plants.push_back(p);
  }
  return plants;
}

namespace {
using Kind = RobustStatistic::Kind;
// cvar's row is for messages: it is parsed and named with its alpha.
constexpr NamedValue<Kind> kRobustStatisticNames[] = {{Kind::kMean, "mean"},
                                                      {Kind::kWorst, "worst"},
                                                      {Kind::kCvar, "cvar:ALPHA", "0 < ALPHA <= 1"},
                                                      {Kind::kNominal, "nominal"}};
}  // namespace

RobustStatistic RobustStatistic::Parse(const std::string& text) {
  RobustStatistic s;
  if (text.rfind("cvar:", 0) == 0) {
    s.kind = Kind::kCvar;
    const std::string problem = ParseDouble(text.substr(5), &s.alpha);
    if (problem.empty() && s.alpha > 0 && s.alpha <= 1) return s;
  } else if (const auto* entry = FindName(kRobustStatisticNames, text)) {
    s.kind = entry->value;
    return s;
  }
  throw InvalidArgument("--robust-stat '" + Printable(text) + "': expected " +
                        ValidNames(kRobustStatisticNames, " or "));
}

std::string RobustStatistic::Name() const {
  if (kind != Kind::kCvar) return NameOf(kRobustStatisticNames, kind);
  char text[32];
  std::snprintf(text, sizeof text, "cvar:%g", alpha);
  return text;
}

double RobustStatistic::Of(std::vector<double> costs) const {
  if (costs.empty()) ThrowViolation("RobustStatistic costs.size()", 0, "> 0");
  std::sort(costs.begin(), costs.end(), std::greater<double>());
  size_t take = costs.size();
  if (kind == Kind::kWorst) take = 1;
  if (kind == Kind::kCvar)
    take = std::clamp<size_t>(static_cast<size_t>(std::ceil(alpha * costs.size() - 1e-9)), 1,
                              costs.size());
  return std::accumulate(costs.begin(), costs.begin() + take, 0.0) / static_cast<double>(take);
}

void RobustOptions::Validate() const {
  if (plants < 1) ThrowViolation("--robust", plants, ">= 1 plants");
  if (statistic.kind == RobustStatistic::Kind::kCvar &&
      !(statistic.alpha > 0 && statistic.alpha <= 1))
    ThrowViolation("--robust-stat cvar alpha", statistic.alpha, "in (0, 1]");
}

RobustProblem::RobustProblem(const PlantDistribution& distribution, const RobustOptions& options,
                             const PlantProblemFactory& factory)
    : options_(options) {
  options_.Validate();
  distribution.Validate();
  nominal_ = factory(distribution.nominal);
  plants_ = distribution.Draw(options_.plants, options_.seed);
  for (const StageParams& p : plants_) {
    members_.push_back(factory(p));
    if (members_.back()->bounds().lower != bounds().lower ||
        members_.back()->bounds().upper != bounds().upper)
      throw InvalidArgument("RobustProblem: the members' bounds differ");
  }
}

bool RobustProblem::thread_safe() const {
  bool safe = nominal_->thread_safe();
  for (const auto& m : members_) safe = safe && m->thread_safe();
  return safe;
}

std::vector<double> RobustProblem::Costs(const std::vector<double>& x) const {
  std::vector<double> costs;
  for (const auto& m : members_) costs.push_back(m->Evaluate(x, {}));
  return costs;
}

double RobustProblem::Evaluate(const std::vector<double>& x, const EvaluationRequest&) const {
  if (options_.statistic.kind == RobustStatistic::Kind::kNominal) return nominal_->Evaluate(x, {});
  return options_.statistic.Of(Costs(x));
}

nlohmann::json SpreadJson(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }),
               values.end());
  if (values.empty()) return nullptr;
  std::sort(values.begin(), values.end());
  const double mean = std::accumulate(values.begin(), values.end(), 0.0) / values.size();
  return {{"count", values.size()},
          {"min", values.front()},
          {"q25", Quantile(values, 0.25)},
          {"median", Quantile(values, 0.5)},
          {"mean", mean},
          {"q90", Quantile(values, 0.9)},
          {"max", values.back()}};
}

}  // namespace pzt::tune

#pragma once
// Robust tuning: one candidate evaluated on N plants drawn from a fit's uncertainty, and a
// statistic of the N costs as the value the tuners minimise.
//
// The draw follows the fit (fit.json of `pzt identify`: std_error, correlation,
// correlation_order): the identified coordinates are Gaussian with that correlation, in the
// solver's own coordinates, i.e. log p for the positive parameters (so every drawn m, b, k, d,
// alpha, beta is positive) and p itself for gamma. Draws that are not a valid stage
// (beta + gamma <= 0) are drawn again. Parameters without a standard error keep their value.
// The draw is made once, from its own seed (std::mt19937_64 and Box-Muller, the same on every
// machine), so every evaluation sees the same plants whatever the thread count.
//
// One evaluation of the robust problem counts as one evaluation of the budget (it is one
// candidate), however many plants it simulates.

#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "pzt/core/stage.hpp"
#include "pzt/tune/problem.hpp"

namespace pzt::tune {

// A standard normal draw by Box-Muller from 53-bit uniforms: the same sequence on every
// machine and standard library (std::normal_distribution is implementation-defined).
double StandardNormal(std::mt19937_64& rng);

struct PlantDistribution {
  StageParams nominal;
  std::vector<std::string> names;  // stage parameters with a standard error
  std::vector<double> std_error;   // in the parameters' units
  Eigen::MatrixXd correlation;     // of names, in the solver's coordinates
  // From the fit's conditional_uncertainty: the fit did not explain its log, so its intervals
  // hold only if the model is right (the caller should say so).
  bool conditional = false;
  // From a fit.json; InputError naming the file when it has no usable uncertainty.
  static PlantDistribution FromFitJson(const nlohmann::json& fit, const std::string& file);
  void Validate() const;
  std::vector<StageParams> Draw(int count, std::uint64_t seed) const;
};

// The statistic of the N costs: mean, worst (the maximum), cvar:ALPHA (the mean of the worst
// ceil(ALPHA N), 0 < ALPHA <= 1), or nominal (the nominal plant alone: the baseline, whose
// spread is reported like the others').
struct RobustStatistic {
  enum class Kind { kMean, kWorst, kCvar, kNominal } kind = Kind::kMean;
  double alpha = 0.2;
  static RobustStatistic Parse(const std::string& text);  // errors name --robust-stat
  std::string Name() const;
  double Of(std::vector<double> costs) const;
};

struct RobustOptions {
  int plants = 0;  // N >= 1 draws (0 = not robust)
  RobustStatistic statistic;
  std::uint64_t seed = 1;  // of the draw, apart from the tuner's seed
  void Validate() const;
};

using PlantProblemFactory = std::function<std::unique_ptr<Problem>(const StageParams& plant)>;

class RobustProblem : public Problem {
 public:
  // The members are factory(plant) for each drawn plant (factory(nominal) first, for the
  // nominal statistic and for reports).
  RobustProblem(const PlantDistribution& distribution, const RobustOptions& options,
                const PlantProblemFactory& factory);
  std::string name() const override { return "robust(" + nominal_->name() + ")"; }
  const Bounds& bounds() const override { return nominal_->bounds(); }
  std::vector<std::string> parameter_names() const override { return nominal_->parameter_names(); }
  double Evaluate(const std::vector<double>& x, const EvaluationRequest& request) const override;
  bool thread_safe() const override;
  // The penalised cost of x on every drawn plant.
  std::vector<double> Costs(const std::vector<double>& x) const;
  const std::vector<StageParams>& plants() const { return plants_; }

 private:
  RobustOptions options_;
  std::unique_ptr<Problem> nominal_;
  std::vector<StageParams> plants_;
  std::vector<std::unique_ptr<Problem>> members_;
};

// Spread of a sample: min, quartiles, median, mean, 90th percentile, max (NaN entries are
// left out; all NaN gives nulls).
nlohmann::json SpreadJson(std::vector<double> values);

}  // namespace pzt::tune

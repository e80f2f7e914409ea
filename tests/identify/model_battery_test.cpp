// The battery every registered model runs (ModelRegistry(), model.hpp): each model's Example()
// gives typical parameters, a set that must be refused and a generated log's input. For every
// model: the cost's Jacobian against central differences of its residuals, the rest
// equilibrium (a constant input leaves the output still), the refusal (a run that diverges or
// needs too many steps returns false, the cost no NaN), and a fit of a log generated with the
// typical parameters (at a finer step than the fit's, with noise) recovers them from the
// default start within their intervals. A new model is in the battery by being registered.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <sstream>
#include <string>

#include "example_log.hpp"
#include "pzt/identify/identify.hpp"
#include "pzt/identify/model_cost.hpp"

namespace pzt::identify {
namespace {

class identify_ModelBattery : public ::testing::TestWithParam<ModelPtr> {};

std::string TagOf(const ::testing::TestParamInfo<ModelPtr>& info) {
  std::string tag = info.param->Tag();
  std::replace_if(
      tag.begin(), tag.end(), [](char c) { return !std::isalnum(c); }, '_');
  return tag;
}

TEST_P(identify_ModelBattery, CostJacobianMatchesCentralDifferences) {
  const Model& model = *GetParam();
  const ModelExample example = model.Example();
  const SampledSignal input(example.t_s, example.u);
  const std::vector<double> y(example.t_s.size(), 0.0);
  const ModelOptions options;
  const size_t P = model.Parameters().size(), S = model.InitialStates().size();
  const size_t Q = kNuisanceBase + S, n = y.size();
  std::vector<double> theta(P);
  for (size_t i = 0; i < P; ++i)  // away from the example, so no column is special
    theta[i] = ToSolver(model.Parameters()[i], example.values[i] * (i == 0 ? 1.1 : 1.0));
  for (InitialStateKind kind : {example.initial, InitialStateKind::kRest}) {
    const bool from_rest = kind == InitialStateKind::kRest;
    std::unique_ptr<ceres::CostFunction> cost(
        model.MakeCost({&input, &y, SimulationInput{&input, kind, &options}, from_rest, 10}));
    // offset [um], drift [um/s], delay [ms] (with a free delay's interpolation from rest), then
    // the initial states in solver units.
    std::vector<double> nuisance(Q, 0.1);
    nuisance[kOffset] = 0.5;
    nuisance[kDrift] = 3.0;
    nuisance[kDelay] = from_rest ? 0.05 : 0.0;
    auto evaluate = [&](bool jacobian, std::vector<double>* r, std::vector<double>* j0,
                        std::vector<double>* j1) {
      r->assign(n, 0.0);
      j0->assign(n * P, 0.0);
      j1->assign(n * Q, 0.0);
      const double* parameters[] = {theta.data(), nuisance.data()};
      double* jacobians[] = {j0->data(), j1->data()};
      EXPECT_TRUE(cost->Evaluate(parameters, r->data(), jacobian ? jacobians : nullptr));
    };
    std::vector<double> r, j0, j1, plus, minus, unused0, unused1;
    evaluate(true, &r, &j0, &j1);
    for (size_t i = 0; i < 10; ++i) EXPECT_EQ(r[i], 0.0);  // skipped samples
    auto check = [&](std::vector<double>& block, size_t index, const std::vector<double>& jac,
                     const std::string& name, double tolerance) {
      const double h = 1e-6 * std::max(1.0, std::abs(block[index]));
      const double saved = block[index];
      block[index] = saved + h;
      evaluate(false, &plus, &unused0, &unused1);
      block[index] = saved - h;
      evaluate(false, &minus, &unused0, &unused1);
      block[index] = saved;
      double worst = 0, scale = 0;
      for (size_t i = 0; i < n; ++i) {
        const double fd = (plus[i] - minus[i]) / (2 * h);
        worst = std::max(worst, std::abs(fd - jac[i * block.size() + index]));
        scale = std::max(scale, std::abs(fd));
      }
      EXPECT_GT(scale, 0.0) << model.Tag() << " " << name;
      EXPECT_LE(worst, tolerance * scale)
          << model.Tag() << " " << name << " " << InitialStateKindName(kind);
    };
    // The parameters free by default (the others may take another path when freed, e.g. the
    // stage's n), offset and drift (closed forms), the delay and the free states from rest.
    for (size_t i = 0; i < P; ++i)
      if (model.Parameters()[i].free_by_default)
        check(theta, i, j0, model.Parameters()[i].name, example.jacobian_tolerance);
    check(nuisance, kOffset, j1, "offset", 1e-6);
    check(nuisance, kDrift, j1, "drift", 1e-6);
    if (!from_rest) continue;
    check(nuisance, kDelay, j1, "delay", example.jacobian_tolerance);
    for (size_t s = 0; s < S; ++s)
      if (model.InitialStates()[s].free_by_default)
        check(nuisance, kNuisanceBase + s, j1, model.InitialStates()[s].name,
              example.jacobian_tolerance);
  }
}

TEST_P(identify_ModelBattery, RestIsAnEquilibrium) {
  const Model& model = *GetParam();
  const ModelExample example = model.Example();
  const std::vector<double> constant(example.t_s.size(), example.u.front());
  const SampledSignal input(example.t_s, constant);
  const ModelOptions options;
  const std::vector<double> state0(model.InitialStates().size(), 0.0);
  std::vector<double> x, v;
  ASSERT_TRUE(model.Simulate(example.values, {&input, InitialStateKind::kRest, &options},
                             state0.data(), &x, &v));
  double scale = 0.0;  // of the example's response, for the tolerance
  std::vector<double> response;
  const SampledSignal driven(example.t_s, example.u);
  ASSERT_TRUE(model.Simulate(example.values, {&driven, InitialStateKind::kRest, &options},
                             state0.data(), &response, nullptr));
  for (double r : response) scale = std::max(scale, std::abs(r - response.front()));
  ASSERT_GT(scale, 0.0);
  for (size_t i = 0; i < x.size(); ++i) {
    ASSERT_LE(std::abs(x[i] - x.front()), 1e-9 * scale) << model.Tag() << " sample " << i;
    ASSERT_LE(std::abs(v[i]), 1e-9 * scale) << model.Tag() << " sample " << i;
  }
}

TEST_P(identify_ModelBattery, ARefusedRunReturnsFalseNotNaN) {
  const Model& model = *GetParam();
  const ModelExample example = model.Example();
  const SampledSignal input(example.t_s, example.u);
  const ModelOptions options;
  const std::vector<double> state0(model.InitialStates().size(), 0.0);
  std::vector<double> x;
  EXPECT_FALSE(model.Simulate(example.refused, {&input, example.initial, &options}, state0.data(),
                              &x, nullptr));
  const std::vector<double> y(example.t_s.size(), 0.0);
  std::unique_ptr<ceres::CostFunction> cost(
      model.MakeCost({&input, &y, SimulationInput{&input, example.initial, &options}, false, 0}));
  std::vector<double> theta, nuisance(kNuisanceBase + model.InitialStates().size(), 0.0);
  for (size_t i = 0; i < example.refused.size(); ++i)
    theta.push_back(ToSolver(model.Parameters()[i], example.refused[i]));
  const double* parameters[] = {theta.data(), nuisance.data()};
  std::vector<double> residuals(y.size());
  EXPECT_FALSE(cost->Evaluate(parameters, residuals.data(), nullptr));
}

TEST_P(identify_ModelBattery, RecoversAGeneratedLogFromTheDefaultStart) {
  const Model& model = *GetParam();
  const ModelExample example = model.Example();
  const StageLog log = GeneratedLog(model, example, 11);
  IdentifyOptions options;
  options.initial_state = example.initial == InitialStateKind::kRest
                              ? InitialStateChoice::kRest
                              : InitialStateChoice::kZeroHistory;
  const IdentifyResult r = Identify({log}, ParameterSpec(GetParam()), options);
  std::ostringstream fitted;
  for (size_t i = 0; i < r.values.size(); ++i)
    fitted << " " << model.Parameters()[i].name << " " << r.values[i] << " (" << example.values[i]
           << ")";
  ASSERT_TRUE(r.converged) << model.Tag() << ": " << r.termination << ", " << r.iterations
                           << " iterations, RMSE " << r.logs.front().rmse_m << " m;"
                           << fitted.str();
  EXPECT_NEAR(r.logs.front().rmse_m, example.noise_m, 0.05 * example.noise_m)
      << model.Tag() << ";" << fitted.str();
  ASSERT_TRUE(r.uncertainty.available)
      << model.Tag() << ": " << r.uncertainty.message << ";" << fitted.str();
  const auto& params = model.Parameters();
  int estimated = 0;
  for (size_t i = 0; i < params.size(); ++i) {
    const auto at =
        std::find(r.uncertainty.names.begin(), r.uncertainty.names.end(), params[i].name);
    if (at == r.uncertainty.names.end()) {  // fixed: kept at the example's value
      EXPECT_EQ(r.values[i], example.values[i]) << model.Tag() << " " << params[i].name;
      continue;
    }
    ++estimated;
    const double sigma = r.uncertainty.std_error[at - r.uncertainty.names.begin()];
    EXPECT_LT(std::abs(r.values[i] - example.values[i]), 4 * sigma)
        << model.Tag() << " " << params[i].name << " = " << r.values[i] << " +- " << sigma
        << ", truth " << example.values[i];
  }
  EXPECT_GT(estimated, 0) << model.Tag();
}

INSTANTIATE_TEST_SUITE_P(registry, identify_ModelBattery, ::testing::ValuesIn(ModelRegistry()),
                         TagOf);

}  // namespace
}  // namespace pzt::identify

#pragma once
// A model's example log (Model::Example) for the tests of the registry's models.

#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pzt/identify/model.hpp"

namespace pzt::identify {

// The log the example describes, generated with the model's own simulation at a fifth of the
// fit's step (the fit's own step would make the recovery exact by construction), with noise.
inline StageLog GeneratedLog(const Model& model, const ModelExample& example, uint64_t seed) {
  StageLog log;
  log.file = model.Tag() + "-example";
  log.t_s = example.t_s;
  log.u_V = example.u;
  const SampledSignal input(log.t_s, log.u_V);
  ModelOptions fine;
  fine.stability_fraction = 0.1;
  fine.max_substeps = 1024;
  const std::vector<double> state0(model.InitialStates().size(), 0.0);
  std::vector<double> y;
  EXPECT_TRUE(
      model.Simulate(example.values, {&input, example.initial, &fine}, state0.data(), &y, nullptr));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, example.noise_m);
  for (double& yi : y) yi += noise(rng);
  log.y_m = y;
  log.line.resize(y.size());
  for (size_t i = 0; i < y.size(); ++i) log.line[i] = i + 2;
  return log;
}

}  // namespace pzt::identify

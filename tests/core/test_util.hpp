#pragma once
// Shared helpers for the core tests.

#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "pzt/core/simulation.hpp"

namespace pzt::testing {

// Relative closeness that prints both values and their difference.
inline ::testing::AssertionResult RelativelyNear(double actual, double expected, double rel) {
  const double diff = actual - expected;
  if (std::abs(diff) <= rel * std::abs(expected)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "actual " << actual << ", expected " << expected << ", difference " << diff
         << " (relative " << diff / expected << ", allowed " << rel << ")";
}

inline LoopSpec<double> ThesisLoop(LoopMode mode, SignalPtr reference, PidGains gains = {}) {
  LoopSpec<double> spec;
  spec.controller.mode = mode;
  spec.gains = gains;
  spec.reference = std::move(reference);
  return PrepareLoopSpec(spec);
}

inline SimulationOptions TraceEvery(double interval_s, double t_end_s = 1.0) {
  SimulationOptions o;
  o.t_end_s = t_end_s;
  o.output.interval_s = interval_s;
  return o;
}

}  // namespace pzt::testing

#pragma once
// Small pieces the tuners share (internal to the library).

#include <random>
#include <vector>

#include "pzt/tune/options.hpp"
#include "pzt/tune/problem.hpp"

namespace pzt::tune::detail {

inline std::vector<double> StartingPoint(const Bounds& b, const TuneOptions& o) {
  if (!o.initial_point.empty()) return b.Clamp(o.initial_point);
  std::vector<double> x(b.size());
  for (size_t i = 0; i < x.size(); ++i) x[i] = 0.5 * (b.lower[i] + b.upper[i]);
  return x;
}

// Appends one point drawn uniformly in the box to flat.
inline void AppendUniform(const Bounds& b, std::mt19937_64& rng, std::vector<double>* flat) {
  for (size_t i = 0; i < b.size(); ++i)
    flat->push_back(std::uniform_real_distribution<double>(b.lower[i], b.upper[i])(rng));
}

inline double Uniform01(std::mt19937_64& rng) {
  return std::uniform_real_distribution<double>(0.0, 1.0)(rng);
}

}  // namespace pzt::tune::detail

#pragma once
// Helpers that let the kernel run unchanged with double and with ceres::Jet.

#include <cmath>
#include <type_traits>

namespace pzt {

// The value part of a scalar: the number itself for double, the real part of a Jet.
// Control flow (branches, step-size decisions) uses only this, so double and Jet runs take
// identical paths and agree in value.
template <typename T>
double ScalarValue(const T& x) {
  if constexpr (std::is_arithmetic_v<T>) {
    return static_cast<double>(x);
  } else {
    return ScalarValue(x.a);
  }
}

template <typename T>
bool IsFiniteScalar(const T& x) {
  return std::isfinite(ScalarValue(x));
}

template <typename T>
T Clamp(const T& x, double lo, double hi) {
  if (ScalarValue(x) < lo) return T(lo);
  if (ScalarValue(x) > hi) return T(hi);
  return x;
}

}  // namespace pzt

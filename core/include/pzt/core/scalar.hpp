#pragma once
// Helpers that let the kernel run unchanged with double and with ceres::Jet: ScalarTraits (as
// Ceres' jet_traits) is the one place that knows a Jet's members; everything else reads a
// scalar's value and derivative parts through it.

#include <cmath>
#include <type_traits>

namespace pzt {

// A scalar as parts: its value (part 0) and, for a Jet, its derivative parts (parts
// 1..kDerivatives). Doubles (and other arithmetic types) have no derivative parts.
template <typename T, typename = void>
struct ScalarTraits {
  static constexpr int kDerivatives = 0;
  static double Value(const T& x) { return static_cast<double>(x); }
  static void SetValue(T& x, double value) { x = static_cast<T>(value); }
  static double Derivative(const T&, int) { return 0.0; }
  static void SetDerivative(T&, int, double) {}
};

template <typename T>
struct ScalarTraits<T, std::void_t<decltype(T::DIMENSION)>> {
  static constexpr int kDerivatives = T::DIMENSION;
  static double Value(const T& x) { return ScalarTraits<decltype(x.a)>::Value(x.a); }
  static void SetValue(T& x, double value) { x.a = value; }
  static double Derivative(const T& x, int i) { return x.v[i]; }
  static void SetDerivative(T& x, int i, double d) { x.v[i] = d; }
  static const auto& Derivatives(const T& x) { return x.v; }  // an Eigen vector
};

// The value part of a scalar: the number itself for double, the real part of a Jet.
// Control flow (branches, step-size decisions) uses only this, so double and Jet runs take
// identical paths and agree in value.
template <typename T>
double ScalarValue(const T& x) {
  return ScalarTraits<T>::Value(x);
}

// The derivative parts of a Jet (an Eigen vector of ScalarTraits<T>::kDerivatives).
template <typename T>
const auto& ScalarDerivatives(const T& x) {
  return ScalarTraits<T>::Derivatives(x);
}

// Part p of a scalar: its value for p = 0, derivative p - 1 after that.
template <typename T>
constexpr int kScalarParts = 1 + ScalarTraits<T>::kDerivatives;
template <typename T>
double ScalarPart(const T& x, int p) {
  return p == 0 ? ScalarValue(x) : ScalarTraits<T>::Derivative(x, p - 1);
}
template <typename T>
void SetScalarPart(T& x, int p, double value) {
  if (p == 0)
    ScalarTraits<T>::SetValue(x, value);
  else
    ScalarTraits<T>::SetDerivative(x, p - 1, value);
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

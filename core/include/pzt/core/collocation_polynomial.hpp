#pragma once
// The polynomials of exponential collocation (exponential_collocation.hpp) along one step: a
// small dense solve for the Newton iteration on the memory's node values, and the quartic
// (and cubic, for the error) through an output's node values with its exact moments
// int s^k |p| ds and int s^k p^2 ds, split where p changes sign, from which the quadrature
// states t^k |q|^p of any time power k <= kMaxIndexTimePower are integrated exactly.

#include <array>
#include <cmath>
#include <utility>

#include <Eigen/Core>
#include <Eigen/LU>

#include "pzt/core/indices.hpp"
#include "pzt/core/integrator_base.hpp"
#include "pzt/core/scalar.hpp"

namespace pzt {

namespace detail {

// Solves a x = b for 4 unknowns by Gaussian elimination with partial pivoting (on values).
template <typename T>
bool SolveSmall(std::array<std::array<T, 4>, 4>& a, std::array<T, 4>& b) {
  constexpr int n = 4;
  for (int col = 0; col < n; ++col) {
    int pivot = col;
    for (int r = col + 1; r < n; ++r)
      if (std::abs(ScalarValue(a[r][col])) > std::abs(ScalarValue(a[pivot][col]))) pivot = r;
    if (ScalarValue(a[pivot][col]) == 0.0) return false;
    if (pivot != col) {
      std::swap(a[pivot], a[col]);
      std::swap(b[pivot], b[col]);
    }
    const T inverse = 1.0 / a[col][col];
    a[col][col] = inverse;
    for (int r = col + 1; r < n; ++r) {
      const T f = a[r][col] * inverse;
      for (int c = col + 1; c < n; ++c) a[r][c] -= f * a[col][c];
      b[r] -= f * b[col];
    }
  }
  for (int r = n - 1; r >= 0; --r) {
    for (int c = r + 1; c < n; ++c) b[r] -= a[r][c] * b[c];
    b[r] *= a[r][r];  // the stored inverse of the pivot
  }
  return true;
}

// Lagrange -> power basis on the nodes s = i / 4: coefficients a = V^-1 h of sum_j a_j s^j,
// for the quartic through all five nodes and the cubic through 0, 1/4, 1/2, 1 (node 3 ignored).
inline void NodeBases(Eigen::Matrix<double, 5, 5>* quartic, Eigen::Matrix<double, 5, 5>* cubic) {
  Eigen::Matrix<double, 5, 5> v;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) v(i, j) = std::pow(i / 4.0, j);
  *quartic = v.inverse();
  Eigen::Matrix4d v3;
  const int cubic_nodes[4] = {0, 1, 2, 4};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) v3(i, j) = std::pow(cubic_nodes[i] / 4.0, j);
  const Eigen::Matrix4d v3_inverse = v3.inverse();
  cubic->setZero();
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) (*cubic)(j, cubic_nodes[i]) = v3_inverse(j, i);
}

// The polynomial p(s) = sum_j c_j s^j on s in [0, 1] through an output's values at the step's
// nodes s = i / 4 (coefficients = basis * values; the cubic's basis ignores node 3).
constexpr int kMaxSignChanges = 4;  // of a quartic
template <typename T>
struct OutputMoments;

template <typename T>
class NodePolynomial {
 public:
  template <class Basis>
  NodePolynomial(const Basis& basis, const T* values) {
    for (int j = 0; j < 5; ++j) {
      c_[j] = T(0.0);
      for (int i = 0; i < 5; ++i) c_[j] += basis(j, i) * values[i];
    }
  }

  double Value(double s) const {
    double v = ScalarValue(c_[4]);
    for (int j = 3; j >= 0; --j) v = v * s + ScalarValue(c_[j]);
    return v;
  }

  // Splits [0, 1] where p changes sign: breaks[0] = 0 < ... < breaks[pieces] = 1. Found on a
  // grid of sixteenths and refined by bisection; two sign changes within one sixteenth are
  // missed, which errs by twice the integral of the small |p| between them.
  int SignPieces(double* breaks) const {
    int pieces = 0;
    breaks[0] = 0.0;
    double left = Value(0.0);
    for (int k = 1; k <= 16 && pieces < kMaxSignChanges; ++k) {
      const double right = Value(k / 16.0);
      if ((left < 0.0 && right > 0.0) || (left > 0.0 && right < 0.0)) {
        double lo = (k - 1) / 16.0, hi = k / 16.0;
        const bool rising = left < 0.0;
        for (int iteration = 0; iteration < 30; ++iteration) {  // to 2^-34: |p| error ~1e-20
          const double mid = 0.5 * (lo + hi);
          ((Value(mid) < 0.0) == rising ? lo : hi) = mid;
        }
        breaks[++pieces] = 0.5 * (lo + hi);
      }
      left = right;
    }
    breaks[++pieces] = 1.0;
    return pieces;
  }

  // Integrals over [0, 1] of s^k |p| (with the signs of `signs`, default this polynomial,
  // constant on the pieces) and s^k p^2, k = 0..max_time.
  OutputMoments<T> Moments(const double* breaks, int pieces, int max_time,
                           const NodePolynomial* signs = nullptr) const;

 private:
  std::array<T, 5> c_;
};

template <typename T>
struct OutputMoments {
  // abs[k] = int_0^1 s^k |p| ds (with the signs given), square[k] = int_0^1 s^k p^2 ds, for
  // k up to the highest time power asked for.
  std::array<T, kMaxIndexTimePower + 1> abs, square;

  // The integral of t^time |q|^output over a step of length h from t0, where t = t0 + h s:
  // (t0 + h s)^k = sum_j C(k, j) t0^(k - j) h^j s^j.
  T Integral(const QuadraturePowers& powers, double t0_s, double h_s) const {
    const auto& m = powers.output == 2 ? square : abs;
    const int k = powers.time;
    T sum = T(0.0);
    double binomial = 1.0, h_power = 1.0;  // C(k, j), h^j
    for (int j = 0; j <= k; ++j) {
      double t0_power = 1.0;
      for (int i = j; i < k; ++i) t0_power *= t0_s;
      const T term = binomial * t0_power * h_power * m[j];
      sum = j == 0 ? term : T(sum + term);
      binomial = binomial * (k - j) / (j + 1);
      h_power *= h_s;
    }
    return T(h_s * sum);
  }
};

template <typename T>
OutputMoments<T> NodePolynomial<T>::Moments(const double* breaks, int pieces, int max_time,
                                            const NodePolynomial* signs) const {
  constexpr int kPowers = 9 + kMaxIndexTimePower + 2;  // of s, for s^k p^2
  static constexpr std::array<double, kPowers> kInverse = [] {
    std::array<double, kPowers> inverse{};
    for (int i = 1; i < kPowers; ++i) inverse[i] = 1.0 / i;
    return inverse;
  }();
  if (!signs) signs = this;
  OutputMoments<T> m;
  m.abs.fill(T(0.0));
  m.square.fill(T(0.0));
  for (int piece = 0; piece < pieces; ++piece) {
    const double a = breaks[piece], b = breaks[piece + 1];
    const double sign = signs->Value(0.5 * (a + b)) < 0.0 ? -1.0 : 1.0;
    // a^e and b^e, by products along e: the integrals of s^(e - 1).
    double a_power[6 + kMaxIndexTimePower], b_power[6 + kMaxIndexTimePower];
    a_power[1] = a;
    b_power[1] = b;
    for (int e = 2; e <= 5 + max_time; ++e) {
      a_power[e] = a_power[e - 1] * a;
      b_power[e] = b_power[e - 1] * b;
    }
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k <= max_time; ++k) {
        const double integral = (b_power[j + k + 1] - a_power[j + k + 1]) * kInverse[j + k + 1];
        m.abs[k] += (sign * integral) * c_[j];
      }
  }
  // p^2 = sum_i square_i s^i.
  T square[9];
  for (int i = 0; i < 9; ++i) square[i] = T(0.0);
  for (int i = 0; i < 5; ++i) {
    square[2 * i] += c_[i] * c_[i];
    for (int j = i + 1; j < 5; ++j) square[i + j] += 2.0 * (c_[i] * c_[j]);
  }
  for (int i = 0; i < 9; ++i)
    for (int k = 0; k <= max_time; ++k) m.square[k] += square[i] * kInverse[i + k + 1];
  return m;
}

}  // namespace detail

}  // namespace pzt

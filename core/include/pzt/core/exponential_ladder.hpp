#pragma once
// Matrix exponentials exp(M tau_k) on a dyadic ladder of step sizes tau_k = unit_s 2^k, for
// the exponential collocation method (exponential_collocation.hpp). A level is computed once,
// when first asked for: by squaring the level below when that exists, otherwise directly (a
// Taylor polynomial of a scaled argument, whose squarings give the levels below it on the way).
// Templated on the scalar so that Jets (derivatives with respect to the gains) pass through.

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "pzt/core/scalar.hpp"

namespace pzt {

template <typename T>
class ExponentialLadder {
 public:
  // Augmented systems have at most this many states (the loop's linear states, a constant and
  // the polynomial chain of the memory).
  static constexpr int kMaxSize = 16;
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxSize, kMaxSize>;

  ExponentialLadder() = default;
  // generator = [[A, B], [0, C]] with A of size upper x upper and C strictly upper triangular.
  ExponentialLadder(const Matrix& generator, int upper, double unit_s, int levels)
      : generator_(generator),
        upper_(upper),
        unit_s_(unit_s),
        exp_(levels + 1),
        ready_(levels + 1, false),
        step_s_(levels + 1) {
    for (int level = 0; level <= levels; ++level) step_s_[level] = std::ldexp(unit_s, level);
    norm_ = 0.0;
    for (int j = 0; j < generator.cols(); ++j) {
      double column = 0.0;
      for (int i = 0; i < generator.rows(); ++i) column += std::abs(ScalarValue(generator(i, j)));
      norm_ = std::max(norm_, column);
    }
  }

  double step_s(int level) const { return step_s_[level]; }
  int levels() const { return static_cast<int>(exp_.size()) - 1; }
  long computed() const { return computed_; }

  // out = o exp(M tau_level) for a row vector o.
  template <class Row>
  void RowTimes(const Row& o, int level, Row& out) {
    const Matrix& e = At(level);
    const int size = static_cast<int>(e.rows()), n = upper_;
    out.resize(size);
    const T* __restrict o_data = o.data();
    for (int j = 0; j < size; ++j) {
      const T* __restrict e_j = e.data() + j * size;
      T sum(0.0);
      const int k_end = j < n ? n : j + 1;
      for (int k = 0; k < k_end; ++k) sum += o_data[k] * e_j[k];
      out(j) = sum;
    }
  }

  const Matrix& At(int level) {
    if (!ready_[level]) {
      if (level > 0 && ready_[level - 1]) {
        Square(exp_[level - 1], exp_[level]);
        ready_[level] = true;
        ++computed_;
      } else {
        ComputeDirectly(level);
      }
    }
    return exp_[level];
  }

 private:
  // exp(M tau) = exp(M tau / 2^s)^(2^s) with |M tau / 2^s|_1 <= 1/64, where the Taylor
  // polynomial of degree 7 is exact to ~1e-19 relative; the squarings land on levels below.
  void ComputeDirectly(int level) {
    const double tau = step_s(level);
    int squarings = 0;
    while (norm_ * std::ldexp(tau, -squarings) > 1.0 / 64) ++squarings;
    const double scaled_tau = std::ldexp(tau, -squarings);
    const int size = static_cast<int>(generator_.rows());
    const Matrix x = generator_ * T(scaled_tau);
    Matrix e = Matrix::Identity(size, size), next;
    for (int degree = 7; degree >= 1; --degree) {  // Horner: I + X (I + X / 2 (I + ...))
      Multiply(x, e, next);
      next /= T(double(degree));
      e = next;
      e.diagonal().array() += T(1.0);
    }
    ++computed_;
    for (int i = 0; i < squarings; ++i) {
      const int at = level - squarings + i;
      if (at >= 0 && !ready_[at]) {
        exp_[at] = e;
        ready_[at] = true;
      }
      Matrix squared;
      Square(e, squared);
      e = squared;
      ++computed_;
    }
    exp_[level] = e;
    ready_[level] = true;
  }

  // out = a b for a, b of the generator's structure [[F, G], [0, K]] (the first `upper_` states
  // on top; K upper triangular: a constant and a Taylor chain), which their products keep. The
  // loops skip the zero blocks: about half the multiplications of a full product (with the
  // table of step sizes, 8 % fewer instructions per run than Eigen's block products had).
  void Multiply(const Matrix& a, const Matrix& b, Matrix& out) const {
    const int size = static_cast<int>(a.rows()), n = upper_;
    out.setZero(size, size);
    const T* __restrict a_data = a.data();
    const T* __restrict b_data = b.data();
    T* __restrict out_data = out.data();
    for (int j = 0; j < size; ++j) {
      T* __restrict out_j = out_data + j * size;
      const int k_end = j < n ? n : j + 1;
      for (int k = 0; k < k_end; ++k) {
        const T b_kj = b_data[k + j * size];
        const T* __restrict a_k = a_data + k * size;
        const int i_end = k < n ? n : k + 1;
        for (int i = 0; i < i_end; ++i) out_j[i] += a_k[i] * b_kj;
      }
    }
  }
  void Square(const Matrix& e, Matrix& out) const { Multiply(e, e, out); }

  Matrix generator_;
  int upper_ = 0;
  double unit_s_ = 0.0, norm_ = 0.0;
  std::vector<Matrix> exp_;
  std::vector<bool> ready_;
  std::vector<double> step_s_;
  long computed_ = 0;
};

}  // namespace pzt

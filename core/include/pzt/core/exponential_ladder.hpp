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
  // generator = [[A, B], [0, C]] with A of size upper x upper.
  ExponentialLadder(const Matrix& generator, int upper, double unit_s, int levels)
      : generator_(generator),
        upper_(upper),
        unit_s_(unit_s),
        exp_(levels + 1),
        ready_(levels + 1, false) {
    norm_ = 0.0;
    for (int j = 0; j < generator.cols(); ++j) {
      double column = 0.0;
      for (int i = 0; i < generator.rows(); ++i) column += std::abs(ScalarValue(generator(i, j)));
      norm_ = std::max(norm_, column);
    }
  }

  double step_s(int level) const { return std::ldexp(unit_s_, level); }
  int levels() const { return static_cast<int>(exp_.size()) - 1; }
  long computed() const { return computed_; }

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
    Matrix e = Matrix::Identity(size, size);
    for (int degree = 7; degree >= 1; --degree) {  // Horner: I + X (I + X / 2 (I + ...))
      Matrix next = x.lazyProduct(e);
      next /= T(double(degree));
      e = Matrix::Identity(size, size) + next;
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

  // e^2 for e = [[F, G], [0, K]] (the generator is block upper triangular with the first
  // `upper_` states on top): [[F F, F G + G K], [0, K K]], half the products of a full square.
  // Coefficient-based products: at these sizes they beat the blocked GEMM.
  void Square(const Matrix& e, Matrix& out) const {
    const int size = static_cast<int>(e.rows()), n = upper_, p = size - upper_;
    out.resize(size, size);
    out.topLeftCorner(n, n).noalias() = e.topLeftCorner(n, n).lazyProduct(e.topLeftCorner(n, n));
    out.topRightCorner(n, p).noalias() =
        e.topLeftCorner(n, n).lazyProduct(e.topRightCorner(n, p)) +
        e.topRightCorner(n, p).lazyProduct(e.bottomRightCorner(p, p));
    out.bottomLeftCorner(p, n).setZero();
    out.bottomRightCorner(p, p).noalias() =
        e.bottomRightCorner(p, p).lazyProduct(e.bottomRightCorner(p, p));
  }

  Matrix generator_;
  int upper_ = 0;
  double unit_s_ = 0.0, norm_ = 0.0;
  std::vector<Matrix> exp_;
  std::vector<bool> ready_;
  long computed_ = 0;
};

}  // namespace pzt

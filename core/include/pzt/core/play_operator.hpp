#pragma once
// The Prandtl-Ishlinskii (PI) operator: a weighted sum of play (backlash) operators
//
//   P[u](t) = sum_j w_j F_{r_j}[u](t),   F_r[u](t) = max(u(t) - r, min(u(t) + r, F_r(t-)))
//
// with thresholds 0 = r_0 < r_1 < ... (docs/model.md, "Prandtl-Ishlinskii"). Each play's
// output after a monotone move of u to u1 depends only on its state before and on u1, so the
// operator, like the Bouc-Wen update of hysteresis.hpp, is exact over any monotone increment.
//
// With w_0 > 0 and w_j >= 0 the operator is strictly increasing on every monotone branch and
// its inverse is again a PI operator (Inverse(); Krasnosel'skii and Pokrovskii 1989, Kuhnen
// 2003): the inverse of the initial-loading curve phi(r) = sum_{i: r_i < r} w_i (r - r_i)
// gives the inverse's thresholds s_j = phi(r_j) = sum_{i<=j} w_i (r_j - r_i) and weights
// 1 / w_0 and -w_j / (W_j W_{j-1}), W_j = sum_{i<=j} w_i. Started both from rest (every play at
// 0), P^-1[P[u]] = u for every input path.

#include <algorithm>
#include <string>
#include <vector>

#include "pzt/core/scalar.hpp"

namespace pzt {

struct PlayOperator {
  std::vector<double> thresholds;  // r_j, r_0 = 0, strictly increasing [input unit]
  std::vector<double> weights;     // w_j [output unit / input unit]

  // Throws InvalidArgument: sizes equal and > 0, r_0 = 0, increasing, all finite.
  void Validate() const;
  // Whether Inverse() exists: w_0 > 0 and every w_j >= 0.
  bool Invertible() const;
  // The inverse operator (throws InvalidArgument naming the weight when !Invertible()).
  PlayOperator Inverse() const;
  // sum_j w_j: the slope of a monotone branch once every play moves.
  double TotalWeight() const;
};

// The plays' states along an input path, anchored at the last input they were moved to: the
// output at a new input u is exact for a monotone move from the anchor (Output(u)); MoveTo(u)
// makes u the new anchor. Templated so that Ceres Jets pass through.
template <typename T>
class PlayPath {
 public:
  PlayPath() = default;
  // At rest (every play at 0, as at 0 V before the first input), moved to u0.
  PlayPath(const PlayOperator& op, const T& u0) : op_(&op), state_(op.thresholds.size(), T(0.0)) {
    MoveTo(u0);
  }

  bool empty() const { return op_ == nullptr; }
  // P at the anchor.
  const T& anchor_output() const { return output_; }

  // P after a monotone move of the input from the anchor to u.
  T Output(const T& u) const {
    T sum(0.0);
    for (size_t j = 0; j < state_.size(); ++j)
      sum += op_->weights[j] * Play(state_[j], u, op_->thresholds[j]);
    return sum;
  }

  void MoveTo(const T& u) {
    T sum(0.0);
    for (size_t j = 0; j < state_.size(); ++j) {
      state_[j] = Play(state_[j], u, op_->thresholds[j]);
      sum += op_->weights[j] * state_[j];
    }
    output_ = sum;
  }

 private:
  // max(u - r, min(u + r, state)), choosing among scalars by value so that Jets keep the
  // derivative of the branch taken.
  static T Play(const T& state, const T& u, double r) {
    const double s = ScalarValue(state), v = ScalarValue(u);
    if (s < v - r) return T(u - r);
    if (s > v + r) return T(u + r);
    return state;
  }

  const PlayOperator* op_ = nullptr;
  std::vector<T> state_;
  T output_ = T(0.0);
};

}  // namespace pzt

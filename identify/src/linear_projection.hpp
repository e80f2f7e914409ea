#pragma once
// The linear parts of a variable-projection start (docs/identify.md, "Model families"): a
// non-negative least-squares solve, and the responses of the stage's linear mechanics to many
// drive columns at once, exactly, so that a grid over the mechanics' lag solves the terms that
// enter linearly (play-operator weights, even term, creep gains) for each candidate lag.

#include <vector>

#include <Eigen/Dense>

#include "pzt/core/signals.hpp"

namespace pzt::identify::detail {

// Least squares of target ~ a w with w_j >= 0 where nonnegative[j], the others free: the
// active-set method of Lawson and Hanson (Solving Least Squares Problems, 1974, ch. 23), which
// ends at the constrained minimum. Eigen 3.4 has no NNLS module; the passive set's least
// squares are Eigen's QR.
Eigen::VectorXd NonNegativeLeastSquares(const Eigen::MatrixXd& a, const Eigen::VectorXd& target,
                                        const std::vector<bool>& nonnegative);

// The same problem for stacked = [a target], the columns of a scaled to norm 1 (in place),
// reduced first to the R of the QR of [a target] (||a w - target|| = ||R_a w - q||), so the
// active-set passes factor small matrices. Returns the weights of the unscaled columns; *sse
// the sum of squares left (infinite when a or target is not finite).
Eigen::VectorXd ProjectedLeastSquares(Eigen::MatrixXd* stacked,
                                      const std::vector<bool>& nonnegative, double* sse);

// The output x of m x'' + b x' + k x = k v for each column of `drive` (v at every sample time
// t, linear between samples or held, as InputHold says), starting at rest at x = v(t0) (rest)
// or at x = 0 (zero history, the drive jumping to v(t0)). Exact: each interval's transition is
// the matrix exponential of the mechanics with the drive's ramp as extra states.
void LagResponses(double m, double b, double k, const std::vector<double>& t,
                  const Eigen::MatrixXd& drive, bool rest, InputHold hold, Eigen::MatrixXd* out);

}  // namespace pzt::identify::detail

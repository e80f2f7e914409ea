#pragma once
// Luenberger observer of the stage state [x, x', h] (thesis section 5.2).
//
//   xhat' = A xhat + B [u; u'] + N xhat |u'| + I |xhat| u' + L (y - C xhat)
//
// The gain L is placed from the requested poles of A - L C by Ackermann's formula.

#include <array>
#include <complex>

#include <Eigen/Core>

#include "pzt/core/stage.hpp"

namespace pzt {

struct ObserverDesign {
  Eigen::Matrix3d A;                                // linear part of the state matrix
  Eigen::RowVector3d C;                             // y = C [x, x', h]
  Eigen::Vector3d L;                                // observer gain
  std::array<std::complex<double>, 3> eigenvalues;  // of A - L C, slowest first
};

Eigen::Matrix3d StageStateMatrix(const StageParams& params);

// Throws InvalidArgument when a pole is not finite or the poles are not all distinct.
ObserverDesign DesignObserver(const StageParams& model,
                              const std::array<double, 3>& poles_rad_per_s);

}  // namespace pzt

#pragma once
// Classical stability margins of the stage loop, linearised at an operating point: gain margin,
// phase margin, peak sensitivity Ms = max |1 / (1 + L)| and the closed-loop bandwidth (where
// |T| = |L / (1 + L)| falls 3 dB below its low-frequency value), as MATLAB's allmargin and
// bandwidth(feedback(L, 1)) report them.
//
// The loop is broken at the plant input (the applied voltage): L(s) = -u_out(s) / u_in(s) for
// u_ref = 0, with the controller seeing the measured x and, for the exact derivative, the
// velocity. Everything that feeds back is in it: the PID (derivative filter included), the
// observer's innovation path to the feedforward hhat / d (the thesis' observer returns y to u
// with a DC gain of -1 / d through its slow poles), the amplifier's slew tracking lag, and for
// an observer driven by the applied voltage the algebraic loop u -> hhat -> u.
//
// Hysteresis is linearised by its local slope: around a state h the Bouc-Wen term moves as
// dh = (dh/du)(h, sign du) du, which is rate independent, so over a small perturbation the
// plant is m x'' + b x' + k x = k (d - dh/du) u. The slope differs between rising and falling
// input (that is the hysteresis), and a small oscillation about the operating point visits
// both, so the margins are computed for both branches and the worse of the two is reported
// (both are kept). A saturated amplifier at the operating point opens the loop; the margins are
// then those of the unsaturated linearisation and `saturated` says so.

#include <complex>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pzt/core/stage_loop.hpp"

namespace pzt::tune {

// Where the loop is linearised: the final state of a run.
struct OperatingPoint {
  double h_m = 0.0;     // plant hysteresis term
  double hhat_m = 0.0;  // observer estimate
  double u_V = 0.0;     // applied voltage
};

struct LoopMargins {
  // Factor by which the loop gain may grow before instability (at a -180 deg crossing);
  // infinity when the phase never crosses -180 deg.
  double gain_margin = std::numeric_limits<double>::infinity();
  double phase_crossover_rad_per_s = std::numeric_limits<double>::quiet_NaN();
  // 180 deg + arg L at the gain crossover (|L| = 1), the smallest over all crossovers, in
  // (-180, 180]; infinity when |L| never crosses 1.
  double phase_margin_deg = std::numeric_limits<double>::infinity();
  double gain_crossover_rad_per_s = std::numeric_limits<double>::quiet_NaN();
  double sensitivity_peak = 1.0;  // Ms; infinity when the closed loop is unstable
  double sensitivity_peak_rad_per_s = std::numeric_limits<double>::quiet_NaN();
  // First frequency where |T| < |T(0)| / sqrt 2; infinity when it never falls below.
  double bandwidth_rad_per_s = std::numeric_limits<double>::infinity();
  bool closed_loop_stable = true;  // eigenvalues of the linearised closed loop
  bool saturated = false;          // the applied voltage sits at a limit at the operating point
  double plant_slope = 0.0;        // dh/du of the plant used [m/V]
  std::string branch;              // "rising", "falling", or "worst of rising and falling"
  double gain_margin_dB() const;
};

// The loop broken at the plant input, as a state space from u_in to u_out.
struct LinearLoop {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  double D = 0.0;
  // L(j w) = -(C (j w I - A)^-1 B + D).
  std::complex<double> ReturnRatio(double w_rad_per_s) const;
  bool ClosedLoopStable() const;
};

// spec: a prepared loop (observer gain designed) with its gains. plant_slope and
// observer_slope: dh/du of the plant and of the observer model [m/V] (the observer's is used
// only when it is driven by the applied voltage).
LinearLoop LineariseLoop(const LoopSpec<double>& spec, double plant_slope_m_per_V,
                         double observer_slope_m_per_V);

// Margins of L over 1e-2 .. 1e7 rad/s (40 points a decade, crossings and the peak refined).
LoopMargins ComputeMargins(const LinearLoop& loop);
// The same for any return ratio L(w) over [w_lo, w_hi] (a discrete loop: up to pi / Ts), its
// closed loop's stability given.
LoopMargins MarginsOfResponse(const std::function<std::complex<double>(double)>& return_ratio,
                              double w_lo_rad_per_s, double w_hi_rad_per_s,
                              bool closed_loop_stable);

// Both hysteresis branches at the operating point; the worse of the two, both in *branches.
LoopMargins MarginsAt(const LoopSpec<double>& spec, const OperatingPoint& point,
                      std::vector<LoopMargins>* branches = nullptr);

// The worse of two (smaller margins and bandwidth, larger Ms; "saturated" if either is).
LoopMargins Worse(const LoopMargins& a, const LoopMargins& b);

}  // namespace pzt::tune

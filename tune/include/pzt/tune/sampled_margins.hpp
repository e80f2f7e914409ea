#pragma once
// The deployed loop in the frequency domain: the continuous stage under a discrete law at Ts
// with a zero-order hold (and whatever computation delay the law carries), linearised at an
// operating point, as the discrete return ratio L(z) = -C(z) P(z) on the unit circle
// z = exp(j w Ts), 0 < w <= pi / Ts. Its margins are those MATLAB's margin(C * c2d(G, Ts,
// 'zoh')) reports: exact at the sample instants, the hold and the delay included.
//
// P(z) is the stage linearised as LoopMargins does (hysteresis as its local slope, rising or
// falling branch), discretised exactly for a held input. C(z), from the measured displacement
// to the held voltage, is measured, not derived: the law is a black box (pzt's, ros2's,
// linuxcnc's), so it is run twice from the same start at a constant reference, once with a
// small impulse on its measurement, and the difference is its impulse response. An integral
// makes the response tend to a constant c; C(z) = sum (h_n - c) z^-n + c / (1 - z^-1).
// Closed-loop stability: the winding number of 1 + L along the unit circle (indented around
// the integrator's pole at z = 1), zero when every closed-loop pole lies inside it.

#include <complex>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "pzt/core/sampled_data.hpp"
#include "pzt/core/stage.hpp"
#include "pzt/tune/loop_margins.hpp"

namespace pzt::tune {

struct SampledLoopResponse {
  double sample_time_s = 1e-4;
  std::vector<double> impulse_V_per_m;            // h_n - c, n = 0 .. N-1
  double integral_V_per_m = 0.0;                  // c: the response's limit
  Eigen::Matrix2d phi = Eigen::Matrix2d::Zero();  // plant [x, v] over one held sample
  Eigen::Vector2d gamma = Eigen::Vector2d::Zero();
  double u_min_V = 0.0, u_max_V = 0.0;  // the unperturbed law's output while measured
  // Frequency responses at exp(j w Ts), 0 < w <= pi / Ts.
  std::complex<double> Controller(double w_rad_per_s) const;  // du / dy [V/m]
  std::complex<double> Plant(double w_rad_per_s) const;       // dx / du [m/V]
  std::complex<double> ReturnRatio(double w_rad_per_s) const;
  double nyquist_rad_per_s() const;
};

// A fresh law for every call (two runs from the same start must be identical).
using LawMaker = std::function<SampledController()>;

// The law measured at reference u_ref_V with its measurement at y_m (e.g. the model's
// displacement for u_ref, where the PID's error is zero) after settle_s, then over
// memory_s; du_sign picks the hysteresis branch of the impulse (and of P).
SampledLoopResponse LineariseSampledLoop(const StageParams& plant, double plant_slope_m_per_V,
                                         const LawMaker& make_law, double u_ref_V, double y_m,
                                         double sample_time_s, double du_sign,
                                         double settle_s = 0.05, double memory_s = 0.25);

// Margins of the discrete loop over 1e-2 rad/s .. pi / Ts, as ComputeMargins, with stability
// from the winding number.
LoopMargins ComputeSampledMargins(const SampledLoopResponse& loop);

}  // namespace pzt::tune

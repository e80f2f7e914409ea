#pragma once
// Rate-independent Bouc-Wen hysteresis, advanced exactly over an input increment.
//
// Dividing h' by u' gives dh/du = alpha d - (beta s sgn(h) + gamma) |h|^n with s = sgn(du):
// the hysteresis is a function of the input path, not of time. For n = 1 it is linear in h on
// each sign region of h, so a monotone increment has a closed form (an exponential in du, with
// the zero crossing of h handled). That is exact whatever the input rate, which matters because
// the applied voltage of a hybrid step moves at ~1e7 V/s: a time-ODE for h is stiff there.

#include <algorithm>
#include <cmath>

#include "pzt/core/scalar.hpp"
#include "pzt/core/stage.hpp"

namespace pzt {

template <typename T>
struct HysteresisCoefficients {
  T gain_m_per_V;  // alpha d [m/V]
  T beta_per_V;
  T gamma_per_V;
  double n = 1.0;

  static HysteresisCoefficients FromStage(const StageParameters<T>& p) {
    return {p.alpha * p.d_m_per_V, p.beta_per_V, p.gamma_per_V, p.n};
  }
};

namespace detail {

// (1 - exp(-x)) / x at x = c du, times du: below |x| = 1e-3 (the small increments of most
// integration steps and samples) its Taylor series to fourth order, whose first omitted term
// is x^5 / 720 < 2e-18 relative, below rounding; expm1 above.
template <typename T>
T RelaxationSeries(const T& x, const T& du) {
  return du * (1.0 - x * (1.0 / 2 - x * (1.0 / 6 - x * (1.0 / 24 - x * (1.0 / 120)))));
}

// (1 - exp(-c du)) / c, which tends to du as c -> 0.
template <typename T>
T RelaxationFactor(const T& c, const T& du) {
  using std::expm1;
  const T x = c * du;
  if (std::abs(ScalarValue(x)) < 1e-3) return RelaxationSeries(x, du);
  return -expm1(-x) / c;
}

// RelaxationFactor with 1 / c given.
template <typename T>
T RelaxationFactorSeries(const T& c, const T& inv_c, const T& du) {
  using std::expm1;
  const T x = c * du;
  if (std::abs(ScalarValue(x)) < 1e-3) return RelaxationSeries(x, du);
  return -expm1(-x) * inv_c;
}

// Whether h, of the opposite sign to the motion, may reach zero within |du|: false when |du|
// is below a lower bound of the distance du* = log(1 - x) / rate (x = rate h / gain) that
// takes, |h| over the largest slope on the way, gain max(1, 1 - x). Spares the log1p of du*
// on the increments that stay on one side, as most do.
inline bool MayReachZero(double h, double x, double gain, double du) {
  return !(gain > 0) || std::abs(du) * gain * std::max(1.0, 1.0 - x) >= std::abs(h);
}

// h after `substeps` classical Runge-Kutta 4 steps of `step` in u along dh/du = slope(h).
template <typename T, class Slope>
T RungeKuttaSubsteps(const Slope& slope, T h, const T& step, int substeps) {
  for (int i = 0; i < substeps; ++i) {
    const T k1 = slope(h);
    const T k2 = slope(h + 0.5 * step * k1);
    const T k3 = slope(h + 0.5 * step * k2);
    const T k4 = slope(h + step * k3);
    h += step / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return h;
}

// dh/du = gain - (beta s sgn(h) + gamma) |h|^n, integrated in u by RK4 on sub-increments small
// against the voltage scale 1 / (beta + gamma) of the loop.
template <typename T>
T AdvanceGeneralExponent(const HysteresisCoefficients<T>& c, T h, const T& du) {
  using std::abs;
  using std::pow;
  const double s = ScalarValue(du) > 0 ? 1.0 : -1.0;
  auto slope = [&](const T& hv) {
    const double sigma = ScalarValue(hv) > 0 ? 1.0 : (ScalarValue(hv) < 0 ? -1.0 : s);
    return c.gain_m_per_V - (c.beta_per_V * (s * sigma) + c.gamma_per_V) * pow(abs(hv), c.n);
  };
  // The voltage over which h runs a twentieth of its saturation h_sat = (gain / (beta +
  // gamma))^(1/n): 0.05 / (beta + gamma) at n = 1, but at other n beta and gamma are not per
  // volt alone, so the n = 1 scale would be far off (and its count overflow).
  const double gain = ScalarValue(c.gain_m_per_V);
  const double shape = std::max(1e-300, ScalarValue(c.beta_per_V) + ScalarValue(c.gamma_per_V));
  const double scale_V =
      gain > 0 ? 0.05 * std::pow(gain / shape, 1.0 / c.n) / gain : 0.05 / std::max(1e-12, shape);
  const double count = std::ceil(std::abs(ScalarValue(du)) / scale_V);
  const int substeps = static_cast<int>(std::clamp(count, 1.0, 1e6));
  const T step = du / double(substeps);
  return RungeKuttaSubsteps(slope, h, step, substeps);
}

}  // namespace detail

// h after the input moves monotonically by du [V] from a state with hysteresis h [m].
template <typename T>
T AdvanceHysteresis(const HysteresisCoefficients<T>& c, T h, T du) {
  using std::exp;
  using std::log1p;
  const double du_value = ScalarValue(du);
  if (du_value == 0.0) return h;
  if (c.n != 1.0) return detail::AdvanceGeneralExponent(c, h, du);
  const double s = du_value > 0 ? 1.0 : -1.0;
  // At most two regions: h may first run to zero against the direction of motion.
  for (int region = 0; region < 2; ++region) {
    const double h_value = ScalarValue(h);
    const double sigma = h_value > 0 ? 1.0 : (h_value < 0 ? -1.0 : s);
    // dh/du = gain - rate h on this region.
    const T rate = s * c.beta_per_V + sigma * c.gamma_per_V;
    if (sigma != s) {
      // h has the opposite sign to the motion and moves towards zero; it reaches it after
      // du* = log(1 - rate h / gain) / rate (or -h / gain when rate = 0), unless rate h / gain
      // >= 1, where h is beyond an unstable equilibrium and never returns.
      const T x = rate * h / c.gain_m_per_V;
      if (ScalarValue(x) < 1.0 &&
          detail::MayReachZero(h_value, ScalarValue(x), ScalarValue(c.gain_m_per_V), du_value)) {
        const T du_zero =
            std::abs(ScalarValue(rate)) < 1e-12 ? T(-h / c.gain_m_per_V) : T(log1p(-x) / rate);
        if (std::abs(ScalarValue(du_zero)) < std::abs(du_value)) {
          du = du - du_zero;
          h = T(0.0);  // exactly zero at the crossing, whatever the parameters
          continue;    // at h = 0 the region is the one the motion leads into
        }
      }
    }
    const T factor = detail::RelaxationFactor(rate, du);
    return h * (T(1.0) - rate * factor) + c.gain_m_per_V * factor;
  }
  return h;
}

// AdvanceHysteresis from one anchor h0 for many increments: the stages of an integration step
// share their anchor, so what depends on h0 alone (the slope at h0 and where h runs through
// zero against the motion, a log1p) is computed once per direction of motion, leaving one
// expm1 per increment. Agrees with AdvanceHysteresis(c, h0, du) to rounding.
template <typename T>
class HysteresisFromAnchor {
 public:
  HysteresisFromAnchor() = default;
  HysteresisFromAnchor(const HysteresisCoefficients<T>& c, const T& h0) : c_(c), h0_(h0) {}

  const T& anchor() const { return h0_; }

  T operator()(const T& du) const {
    const double du_value = ScalarValue(du);
    if (du_value == 0.0) return h0_;
    if (c_.n != 1.0) return detail::AdvanceGeneralExponent(c_, h0_, du);
    const Direction& d = direction(du_value > 0 ? 1 : 0);
    if (!d.crosses_zero || std::abs(ScalarValue(d.du_zero)) >= std::abs(du_value))
      return d.first.At(h0_, du);
    return d.second.At(T(0.0), T(du - d.du_zero));
  }

 private:
  // dh/du = gain - rate h on one sign region of h: h + (gain - rate h) (1 - exp(-rate du)) / rate.
  struct Region {
    T rate, inv_rate, slope_at_start;
    Region() = default;
    Region(const HysteresisCoefficients<T>& c, double s, double sigma, const T& h_start)
        : rate(s * c.beta_per_V + sigma * c.gamma_per_V),
          inv_rate(ScalarValue(rate) != 0.0 ? T(T(1.0) / rate) : T(0.0)),
          slope_at_start(c.gain_m_per_V - rate * h_start) {}
    T At(const T& h_start, const T& du) const {
      return h_start + slope_at_start * detail::RelaxationFactorSeries(rate, inv_rate, du);
    }
  };
  struct Direction {
    bool ready = false, crosses_zero = false;
    Region first, second;  // second: from h = 0 on, after du_zero
    T du_zero = T(0.0);
  };

  // The regions for motion up (1) or down (0), as AdvanceHysteresis walks them.
  const Direction& direction(int up) const {
    Direction& d = directions_[up];
    if (d.ready) return d;
    using std::log1p;
    const double s = up ? 1.0 : -1.0;
    const double h_value = ScalarValue(h0_);
    const double sigma = h_value > 0 ? 1.0 : (h_value < 0 ? -1.0 : s);
    d.first = Region(c_, s, sigma, h0_);
    if (sigma != s) {
      const T x = d.first.rate * h0_ / c_.gain_m_per_V;
      if (ScalarValue(x) < 1.0) {
        d.crosses_zero = true;
        d.du_zero = std::abs(ScalarValue(d.first.rate)) < 1e-12 ? T(-h0_ / c_.gain_m_per_V)
                                                                : T(log1p(-x) / d.first.rate);
        d.second = Region(c_, s, s, T(0.0));
      }
    }
    d.ready = true;
    return d;
  }

  HysteresisCoefficients<T> c_{T(0.0), T(0.0), T(0.0), 1.0};
  T h0_ = T(0.0);
  mutable Direction directions_[2];
};

// dh/du at hysteresis h for motion in the direction of du_sign: the local slope of the loop.
template <typename T>
T HysteresisSlope(const HysteresisCoefficients<T>& c, const T& h, double du_sign) {
  using std::abs;
  using std::pow;
  const double s = du_sign >= 0 ? 1.0 : -1.0;
  const double h_value = ScalarValue(h);
  const double sigma = h_value > 0 ? 1.0 : (h_value < 0 ? -1.0 : s);
  const T magnitude = c.n == 1.0 ? T(abs(h)) : T(pow(abs(h), c.n));
  return c.gain_m_per_V - (c.beta_per_V * (s * sigma) + c.gamma_per_V) * magnitude;
}

}  // namespace pzt

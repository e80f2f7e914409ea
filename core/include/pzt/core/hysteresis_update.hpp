#pragma once
// AdvanceHysteresis on doubles, specialised for the loops that take one update per sample (the
// plant and the observer of a sampled-data loop): the rates of the four (motion, sign of h)
// regions are computed once from the coefficients, and the update is inlined where it is
// called. The arithmetic is AdvanceHysteresis<double>'s, operation for operation, so the two
// agree to the last bit (core_HysteresisUpdate.AgreesWithAdvanceHysteresisToTheBit).

#include "pzt/core/hysteresis.hpp"

namespace pzt {

class HysteresisUpdate {
 public:
  HysteresisUpdate() : HysteresisUpdate(HysteresisCoefficients<double>{0, 0, 0, 1.0}) {}
  explicit HysteresisUpdate(const HysteresisCoefficients<double>& c) : c_(c) {
    for (int up = 0; up < 2; ++up)
      for (int positive = 0; positive < 2; ++positive)
        rate_[up][positive] =
            (up ? 1.0 : -1.0) * c.beta_per_V + (positive ? 1.0 : -1.0) * c.gamma_per_V;
  }

  const HysteresisCoefficients<double>& coefficients() const { return c_; }

  // h after the input moves monotonically by du [V]: AdvanceHysteresis(c, h, du).
  [[gnu::always_inline]] double operator()(double h, double du) const {
    if (du == 0.0) return h;
    if (c_.n != 1.0) return detail::AdvanceGeneralExponent(c_, h, du);
    const bool up = du > 0;
    // h of the opposite sign to the motion moves towards zero and may cross it (at du*).
    if (h != 0.0 && (h > 0) != up) {
      const double rate = rate_[up][h > 0];
      const double x = rate * h / c_.gain_m_per_V;
      if (x < 1.0 && detail::MayReachZero(h, x, c_.gain_m_per_V, du)) {
        const double du_zero =
            std::abs(rate) < 1e-12 ? -h / c_.gain_m_per_V : std::log1p(-x) / rate;
        if (std::abs(du_zero) < std::abs(du)) return Relax(rate_[up][up], 0.0, du - du_zero);
      }
      return Relax(rate, h, du);
    }
    // h = 0 takes the region the motion leads into.
    return Relax(rate_[up][h == 0.0 ? up : h > 0], h, du);
  }

 private:
  // dh/du = gain - rate h over du: h + (gain - rate h) (1 - exp(-rate du)) / rate, written as
  // AdvanceHysteresis writes it.
  double Relax(double rate, double h, double du) const {
    const double factor = detail::RelaxationFactor(rate, du);
    return h * (1.0 - rate * factor) + c_.gain_m_per_V * factor;
  }

  HysteresisCoefficients<double> c_;
  double rate_[2][2];  // [motion up][h > 0]: beta s + gamma sgn(h)
};

}  // namespace pzt

#pragma once
// The stage alone, driven by a logged voltage: a lean System for the integrator
// (pzt/core/integrator.hpp) that identification runs thousands of times.
//
// Same plant as StageLoop in LoopMode::kOpenLoop (m x'' + b x' + k x = k (d u - h), h by the
// exact update of hysteresis.hpp from an anchor), with two states instead of thirteen. The
// input is a SampledSignal; the system keeps a cursor on the current segment, because a binary
// search per derivative evaluation costs as much as the plant itself at 10k samples.

#include <algorithm>
#include <array>
#include <cmath>

#include "pzt/core/hysteresis.hpp"
#include "pzt/core/integrator_base.hpp"
#include "pzt/core/scalar.hpp"
#include "pzt/core/signals.hpp"
#include "pzt/core/stage.hpp"

namespace pzt {

// |h|^n with a differentiable exponent: exp(n log |h|), and exactly 0 at h = 0, where |h|^n
// and its derivatives in n and (n > 1) in h vanish; pow's Jet would take log(0) = -inf there.
template <typename T>
T AbsPower(const T& h, const T& n) {
  using std::abs;
  using std::exp;
  using std::log;
  const T magnitude = abs(h);
  if (!(ScalarValue(magnitude) > 0)) return T(0.0);
  return exp(n * log(magnitude));
}

// h after a monotone input increment du for the generalized exponent n as a parameter (the
// kernel's update takes n as a plain number, so it has no derivative in n):
// dh/du = gain - (beta s sgn(h) + gamma) |h|^n, integrated in u by RK4 on sub-increments of 5 %
// of the loop's voltage scale h_sat / gain, h_sat = (gain / (beta + gamma))^(1/n) the value h
// saturates at (beta and gamma have units 1/(V m^(n-1)), so 1 / (beta + gamma) is a voltage
// only at n = 1), at most max_substeps of them. An integration step's increment needs one; a
// jump (the zero-history start) tens. Parameters whose loop saturates within a sliver of the
// increment would need millions (a screening start once spent 200 s there): capped, RK4 is
// inaccurate there and, beyond its stability limit, diverges, and the run is refused.
template <typename T>
T AdvanceWithExponent(const HysteresisCoefficients<T>& c, const T& n, T h, const T& du,
                      int max_substeps = 16) {
  const double du_value = ScalarValue(du);
  if (du_value == 0.0) return h;
  const double s = du_value > 0 ? 1.0 : -1.0;
  auto slope = [&](const T& hv) {
    const double sigma = ScalarValue(hv) > 0 ? 1.0 : (ScalarValue(hv) < 0 ? -1.0 : s);
    return c.gain_m_per_V - (c.beta_per_V * (s * sigma) + c.gamma_per_V) * AbsPower(hv, n);
  };
  const double gain = ScalarValue(c.gain_m_per_V);
  const double shape = std::max(1e-300, ScalarValue(c.beta_per_V) + ScalarValue(c.gamma_per_V));
  const double scale_V = 0.05 * std::pow(gain / shape, 1.0 / ScalarValue(n)) / gain;
  const double count = std::ceil(std::abs(du_value) / scale_V);
  const int substeps = count >= 1 ? static_cast<int>(std::min<double>(count, max_substeps)) : 1;
  const T step = du / double(substeps);
  return pzt::detail::RungeKuttaSubsteps(slope, h, step, substeps);
}

// x's derivative parts carried through a scalar function whose value and slope at x's value
// are given (the chain rule, as ceres::Jet's own functions do it).
template <typename T>
T ChainRule(const T& x, double value, double slope) {
  if constexpr (ScalarTraits<T>::kDerivatives == 0) {
    return T(value);
  } else {
    T result;
    result.a = value;
    result.v = slope * x.v;
    return result;
  }
}

// AdvanceHysteresis (n = 1) from one anchor h0 for the input increments of an integration step,
// du a plain number: what depends on the anchor alone (the slope at h0 per direction of motion,
// the zero crossing's log1p) is computed once, and the relaxation factor (1 - exp(-rate du)) /
// rate is one function of the Jet `rate` by the chain rule instead of a chain of Jet products.
// Agrees with AdvanceHysteresis(c, h0, du) to rounding.
template <typename T>
class AnchoredHysteresis {
 public:
  void Reset(const HysteresisCoefficients<T>& c, const T& h0) {
    c_ = &c;
    h0_ = h0;
    directions_[0].ready = directions_[1].ready = false;
  }

  T operator()(double du) const {
    if (du == 0.0) return h0_;
    const double s = du > 0 ? 1.0 : -1.0;
    Direction& d = directions_[du > 0];
    if (!d.ready) Prepare(s, &d);
    if (d.toward_zero && d.x_value < 1.0 &&
        detail::MayReachZero(ScalarValue(h0_), d.x_value, ScalarValue(c_->gain_m_per_V), du)) {
      if (!d.zero_ready) {
        using std::log1p;
        const T x = d.rate * h0_ / c_->gain_m_per_V;
        d.du_zero = std::abs(ScalarValue(d.rate)) < 1e-12 ? T(-h0_ / c_->gain_m_per_V)
                                                          : T(log1p(-x) / d.rate);
        d.zero_ready = true;
      }
      // Through zero within du: from h = 0 on, the region the motion leads into (rare: once
      // per reversal, so plain Jet arithmetic).
      if (std::abs(ScalarValue(d.du_zero)) < std::abs(du)) {
        const T rest = T(du) - d.du_zero;
        const T rate = s * c_->beta_per_V + s * c_->gamma_per_V;
        return c_->gain_m_per_V * detail::RelaxationFactor(rate, rest);
      }
    }
    return h0_ + d.slope * Factor(d.rate, du);
  }

 private:
  struct Direction {
    bool ready = false, toward_zero = false, zero_ready = false;
    double x_value = 0.0;    // rate h0 / gain
    T rate, slope, du_zero;  // dh/du = gain - rate h on h0's region; the slope at h0
  };

  void Prepare(double s, Direction* d) const {
    const double h_value = ScalarValue(h0_);
    const double sigma = h_value > 0 ? 1.0 : (h_value < 0 ? -1.0 : s);
    d->rate = s * c_->beta_per_V + sigma * c_->gamma_per_V;
    d->slope = c_->gain_m_per_V - d->rate * h0_;
    d->toward_zero = sigma != s;
    d->x_value = ScalarValue(d->rate) * h_value / ScalarValue(c_->gain_m_per_V);
    d->zero_ready = false;
    d->ready = true;
  }

  // (1 - exp(-rate du)) / rate and its derivative in rate, (du exp(-rate du) - factor) / rate;
  // below |rate du| = 1e-3 their Taylor series (RelaxationSeries's, to rounding).
  static T Factor(const T& rate, double du) {
    const double r = ScalarValue(rate), x = r * du;
    double value, slope;
    if (std::abs(x) < 1e-3) {
      value = du * (1.0 - x * (1.0 / 2 - x * (1.0 / 6 - x * (1.0 / 24 - x * (1.0 / 120)))));
      slope = -du * du * (1.0 / 2 - x * (2.0 / 6 - x * (3.0 / 24 - x * (4.0 / 120))));
    } else {
      const double e = std::expm1(-x);
      value = -e / r;
      slope = (du * (1.0 + e) - value) / r;
    }
    return ChainRule(rate, value, slope);
  }

  const HysteresisCoefficients<T>* c_ = nullptr;
  T h0_;
  mutable Direction directions_[2];
};

template <typename T>
class PiezoStageSystem : public SystemTypes<T, 2> {
 public:
  enum StateIndex { kX, kV, kCount };
  using typename SystemTypes<T, 2>::State;

  // `input` must outlive the system. h0_m is h at the first sample. The hysteresis exponent
  // n (plant.n as a differentiable scalar) takes the generalized update when it is not 1 or
  // when `general_exponent` says its derivative is needed.
  PiezoStageSystem(const StageParameters<T>& plant, const SampledSignal& input, T h0_m = T(0.0),
                   double divergence_limit_m = 1.0, InputHold hold = InputHold::kLinear,
                   T exponent = T(1.0), bool general_exponent = false)
      : exponent_(exponent),
        general_exponent_(general_exponent || ScalarValue(exponent) != 1.0),
        plant_(plant),
        hyst_(HysteresisCoefficients<T>::FromStage(plant)),
        motion_(plant),
        t_(input.times()),
        u_(input.values()),
        h_anchor_(h0_m),
        divergence_limit_m_(divergence_limit_m),
        hold_(hold) {}

  // At rest in equilibrium with the first sample: x = d u(t0) - h0, x' = 0.
  State Initialize() {
    Reset();
    return {plant_.d_m_per_V * u_anchor_ - h_anchor_, T(0.0)};
  }
  // At rest at 0 V with h = 0 before the log; the input jumps to u(t0) at t0, so h follows
  // the jump (exactly, being rate independent) and the mechanics start from x = x' = 0.
  State InitializeFromZeroHistory() {
    h_anchor_ = Advance(T(0.0), u_.front(), 4096);
    Reset();
    return {T(0.0), T(0.0)};
  }
  // Any state at t0: x, x' given, h0 as constructed.
  State InitializeAt(const T& x0_m, const T& v0_m_per_s) {
    Reset();
    return {x0_m, v0_m_per_s};
  }

  double Derivatives(double t, Side side, const State& y, State& dy) const {
    const double u = Input(t, side);
    const T h = Hysteresis(u);
    dy[kX] = y[kV];
    dy[kV] = motion_.Acceleration(y[kX], y[kV], u, h);
    return u;
  }

  double MemoryInput(double t, Side side, const State&) const { return Input(t, side); }
  int ActiveStates() const { return kCount; }

  void AcceptStep(double t, State&) { Anchor(t, Side::kLeft); }
  void Restart(double t, State&) {
    while (segment_ + 1 < t_.size() && t_[segment_ + 1] <= t) ++segment_;
    Anchor(t, Side::kRight);
  }
  double NextBreakpoint(double t) const {
    if (segment_ + 1 < t_.size() && t_[segment_ + 1] > t && (segment_ == 0 || t >= t_[segment_]))
      return t_[segment_ + 1];
    const auto it = std::upper_bound(t_.begin(), t_.end(), t);
    return it == t_.end() ? kNoBreakpoint : *it;
  }

  double ErrorScale(int i) const { return i == kX ? 1e-6 : 1e-3; }  // 1 um, 1 mm/s
  bool Diverged(const State& y) const { return std::abs(ScalarValue(y[kX])) > divergence_limit_m_; }

 private:
  void Reset() {
    segment_ = 0;
    u_anchor_ = u_.front();
    cache_valid_ = false;
    anchored_.Reset(hyst_, h_anchor_);
  }

  // Linear on the cursor's segment, or held at its left sample (a jump at every sample time,
  // which is a breakpoint); the log's ends hold their values (as SampledSignal does).
  double Input(double t, Side side) const {
    size_t i = segment_;
    if (i + 1 >= t_.size() || t < t_[i] || t > t_[i + 1]) {
      if (t <= t_.front()) return u_.front();
      if (t >= t_.back()) return u_.back();
      i = static_cast<size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
    }
    if (hold_ == InputHold::kZeroOrderHold) {
      if (t >= t_[i + 1]) return side == Side::kLeft ? u_[i] : u_[i + 1];
      if (t <= t_[i] && side == Side::kLeft && i > 0) return u_[i - 1];
      return u_[i];
    }
    if (i != slope_segment_) {  // the division once per segment, not per stage
      slope_ = (u_[i + 1] - u_[i]) / (t_[i + 1] - t_[i]);
      slope_segment_ = i;
    }
    return u_[i] + slope_ * (t - t_[i]);
  }

  // h at input u from the anchor. RK4's two mid-point stages and the step end's AcceptStep
  // repeat the previous input, so one remembered value halves the exact updates.
  const T& Hysteresis(double u) const {
    if (!cache_valid_ || u != cached_u_) {
      cached_h_ = u == u_anchor_      ? h_anchor_
                  : general_exponent_ ? Advance(h_anchor_, u - u_anchor_)
                                      : anchored_(u - u_anchor_);
      cached_u_ = u;
      cache_valid_ = true;
    }
    return cached_h_;
  }

  T Advance(const T& h, double du, int max_substeps = 16) const {
    return general_exponent_ ? AdvanceWithExponent(hyst_, exponent_, h, T(du), max_substeps)
                             : AdvanceHysteresis(hyst_, h, T(du));
  }

  void Anchor(double t, Side side) {
    const double u = Input(t, side);
    if (u == u_anchor_) return;  // h stays at the anchor
    h_anchor_ = Hysteresis(u);
    u_anchor_ = u;
    anchored_.Reset(hyst_, h_anchor_);
  }

  T exponent_;
  bool general_exponent_;
  StageParameters<T> plant_;
  HysteresisCoefficients<T> hyst_;
  StageMotion<T> motion_;
  const std::vector<double>& t_;
  const std::vector<double>& u_;
  size_t segment_ = 0;
  T h_anchor_;
  double u_anchor_ = 0.0;
  double divergence_limit_m_;
  InputHold hold_;
  mutable bool cache_valid_ = false;
  mutable double cached_u_ = 0.0;
  mutable T cached_h_;
  mutable size_t slope_segment_ = size_t(-1);  // the segment whose input slope is slope_
  mutable double slope_ = 0.0;
  AnchoredHysteresis<T> anchored_;  // from h_anchor_ (n = 1)
};

}  // namespace pzt

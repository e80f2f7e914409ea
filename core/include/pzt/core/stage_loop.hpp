#pragma once
// The piezo stage in its loop: plant, hysteresis observer, feedforward and PID as one system
// for the integrator (see integrator.hpp), templated on the scalar so that Ceres Jets pass
// through it.
//
// The hysteresis terms h (plant) and hhat (observer) are not integrated in time. Each keeps an
// anchor (its value at the input of the last accepted step); within a step it is the exact
// update from the anchor over the input increment (hysteresis.hpp), which assumes the input is
// monotone within one step.
//
// The observer's hhat depends on what drives it. Driven by the reference (the thesis), whose
// slope is known and moderate, hhat is an ordinary state with
//   hhat' = (dh/du)(hhat) u_ref' + L3 (y - xhat)
// and jumps of the reference are applied exactly at breakpoints. Driven by the fast applied
// voltage, hhat uses an anchor like h, and the correction L3 (y - xhat) is integrated over each
// step and folded into the anchor when the step is accepted.

#include <array>
#include <cmath>
#include <limits>
#include <memory>

#include <Eigen/Core>

#include "pzt/core/controller.hpp"
#include "pzt/core/hysteresis.hpp"
#include "pzt/core/indices.hpp"
#include "pzt/core/integrator_base.hpp"
#include "pzt/core/scalar.hpp"
#include "pzt/core/signals.hpp"
#include "pzt/core/stage.hpp"
#include "pzt/core/stage_hysteresis.hpp"

namespace pzt {

// Everything one closed-loop (or open-loop) run needs.
template <typename T>
struct LoopSpec {
  StageParameters<T> plant;  // the stage being driven
  StageParameters<T> model;  // what the observer, the feedforward and e = u_ref - x / d assume
  PidGainsT<T> gains;
  ControllerOptions controller;
  SignalPtr reference;                                      // u_ref [V]
  Eigen::Vector3d observer_gain = Eigen::Vector3d::Zero();  // L, from DesignObserver(model)
};

// `base` with its stage parameters cast to T and these gains: with the gains as Jets, one run
// gives the gradient with respect to them.
template <typename T>
LoopSpec<T> LoopSpecWithGains(const LoopSpec<double>& base, const PidGainsT<T>& gains) {
  LoopSpec<T> spec;
  spec.plant = base.plant.template Cast<T>();
  spec.model = base.model.template Cast<T>();
  spec.gains = gains;
  spec.controller = base.controller;
  spec.reference = base.reference;
  spec.observer_gain = base.observer_gain;
  return spec;
}

// Values of one instant, for traces and costs.
template <typename T>
struct LoopSample {
  double t_s = 0.0;
  T u_ref_V, u_V, x_m, h_m, hhat_m, e_V;
};

template <typename T>
class StageLoop {
 public:
  using Scalar = T;
  enum StateIndex {
    kX,                   // displacement [m]
    kV,                   // velocity [m/s]
    kIntegral,            // integrator output Ki int e [V]
    kXhat,                // observer displacement [m]
    kVhat,                // observer velocity [m/s]
    kObserverHysteresis,  // hhat (reference drive) [m]
    kFirstIndex,          // the integral indices of e in volts, by IntegralSlot (indices.hpp)
    // States only some configurations use; the integrator skips them when none is needed.
    kDerivativeFilter = kFirstIndex + kIntegralIndexCount,  // filtered derivative state [V]
    kAmplifier,                                             // slew-limited amplifier output [V]
    kObserverCorrection,  // int L3 (y - xhat) over the current step (applied drive) [m]
    kCount
  };
  static constexpr int kStates = kCount;
  using State = std::array<T, kStates>;

  explicit StageLoop(const LoopSpec<T>& spec, double divergence_limit_m = 1.0)
      : spec_(spec),
        plant_hyst_(HysteresisCoefficients<T>::FromStage(spec.plant)),
        model_hyst_(HysteresisCoefficients<T>::FromStage(spec.model)),
        inv_d_(T(1.0) / spec.model.d_m_per_V),
        plant_motion_(spec.plant),
        model_motion_(spec.model),
        divergence_limit_m_(divergence_limit_m),
        inverse_(spec.model.play && spec.controller.UsesFeedforward()
                     ? std::make_shared<const PlayOperator>(spec.model.play->Inverse())
                     : nullptr) {}

  // All states zero and every signal at its t = 0 value; the hysteresis paths start at the
  // inputs they see at t = 0 with h = hhat = 0. The derivative filter starts settled so that a
  // step at t = 0 gives no derivative kick.
  State Initialize() {
    State y;
    y.fill(T(0.0));
    freeze_memory_ = true;
    if (inverse_)  // the inverse operator from rest, moved to the first d u_ref
      feedforward_ = PlayPath<T>(
          *inverse_, T(spec_.model.d_m_per_V * spec_.reference->Value(0.0, Side::kRight)));
    const Evaluation ev0 = Evaluate(0.0, Side::kRight, y);
    y[kDerivativeFilter] = ev0.derivative_input;
    const Evaluation ev = Evaluate(0.0, Side::kRight, y);
    freeze_memory_ = false;
    h_path_ = StageHysteresisPath<T>(spec_.plant, plant_hyst_, ev.u);
    hhat_path_ = HysteresisFromAnchor<T>(model_hyst_, T(0.0));
    u_anchor_ = ev.u;
    u_obs_anchor_ = ev.u_obs;
    return y;
  }

  // Returns the applied voltage, the input of the plant's hysteresis.
  double Derivatives(double t, Side side, const State& y, State& dy) const {
    const Evaluation ev = Evaluate(t, side, y);
    DerivativesAt(t, y, ev, dy);
    return ScalarValue(ev.u);
  }

  // The view of the exponential method (exponential_collocation.hpp). Without limits, with the
  // observer driven by a piecewise-constant reference, the loop is affine in its states apart
  // from the plant's hysteresis h, a function of the applied voltage u (itself affine).
  bool AffineBetweenBreakpoints() const {
    const auto& c = spec_.controller;
    // Its Newton on h takes the slope dh/du from h alone, which holds for Bouc-Wen only.
    return !c.Saturates() && !c.SlewLimited() && c.observer_drive == ObserverDrive::kReference &&
           spec_.reference->PiecewiseConstant() && !spec_.plant.play;
  }
  bool IsQuadrature(int i) const { return i >= kFirstIndex && i < kDerivativeFilter; }
  T DerivativesWithMemory(double t, Side side, const State& y, const T& h, State& dy) const {
    Evaluation ev = Evaluate(t, side, y, /*with_plant_hysteresis=*/false);
    ev.h = h;
    DerivativesAt(t, y, ev, dy);
    return ev.u;
  }
  // The error e [V], the argument of the indices.
  T QuadratureOutput(double t, Side side, const State& y) const {
    return Evaluate(t, side, y, /*with_plant_hysteresis=*/false).e;
  }
  // The indices' integrands t^time |e|^output.
  static QuadraturePowers QuadratureIntegrand(int i) {
    const IndexSpec& spec = IntegralSpec(i - kFirstIndex);
    return {spec.time_power, spec.error_power};
  }
  // The indices at a state.
  static IndicesT<T> IndicesOf(const State& y) {
    IndicesT<T> out;
    for (int slot = 0; slot < kIntegralIndexCount; ++slot)
      out.integral[slot] = y[kFirstIndex + slot];
    return out;
  }
  T Memory(const T& u) const { return PlantHysteresis(T(u - u_anchor_)); }
  const T& MemoryAnchor() const { return h_path_.anchor(); }
  const T& MemoryInputAnchor() const { return u_anchor_; }
  T MemorySlope(const T& h, double direction) const {
    return HysteresisSlope(plant_hyst_, h, direction);
  }
  double MemoryScale() const { return 1e-6; }

  double MemoryInput(double t, Side side, const State& y) const {
    return ScalarValue(Evaluate(t, side, y, /*with_plant_hysteresis=*/false).u);
  }

  int ActiveStates() const {
    const auto& c = spec_.controller;
    const bool optional = c.derivative_filter_s > 0 || c.SlewLimited() ||
                          c.observer_drive == ObserverDrive::kAppliedVoltage;
    return optional ? kCount : kDerivativeFilter;
  }

  void AcceptStep(double t, State& y) { Anchor(t, Side::kLeft, y); }
  void Restart(double t, State& y) {
    if (spec_.controller.observer_drive == ObserverDrive::kReference) {
      const double jump =
          spec_.reference->Value(t, Side::kRight) - spec_.reference->Value(t, Side::kLeft);
      y[kObserverHysteresis] = AdvanceHysteresis(model_hyst_, y[kObserverHysteresis], T(jump));
    }
    Anchor(t, Side::kRight, y);
  }
  double NextBreakpoint(double t) const { return spec_.reference->NextBreakpoint(t); }

  double ErrorScale(int i) const {
    // Displacements to 1 um (about 1 V of error), velocities to 1 mm/s, voltages to 1 V,
    // indices to 1 mV s so that a small IAE is still integrated to many digits; an index that
    // does not control the steps (IndexSpec::controls_steps) has an infinite scale.
    if (IsQuadrature(i))
      return IntegralSpec(i - kFirstIndex).controls_steps ? 1e-3
                                                          : std::numeric_limits<double>::infinity();
    switch (i) {
      case kX:
      case kXhat:
      case kObserverHysteresis:
      case kObserverCorrection:
        return 1e-6;
      case kV:
      case kVhat:
        return 1e-3;
      default:
        return 1.0;
    }
  }

  bool Diverged(const State& y) const {
    return std::abs(ScalarValue(y[kX])) > divergence_limit_m_ ||
           std::abs(ScalarValue(y[kXhat])) > divergence_limit_m_;
  }

  LoopSample<T> Sample(double t, Side side, const State& y) const {
    const Evaluation ev = Evaluate(t, side, y);
    return {t, ev.r, ev.u, y[kX], ev.h, ev.hhat, ev.e};
  }

  const LoopSpec<T>& spec() const { return spec_; }

 private:
  struct Evaluation {
    T r, r_slope, e, derivative_input, hhat, u_cmd, u_sat, u, u_obs, h;
  };

  void DerivativesAt(double t, const State& y, const Evaluation& ev, State& dy) const {
    const auto& c = spec_.controller;
    const Eigen::Vector3d& L = spec_.observer_gain;
    dy[kX] = y[kV];
    dy[kV] = plant_motion_.Acceleration(y[kX], y[kV], ev.u, ev.h);
    const T innovation = y[kX] - y[kXhat];
    dy[kXhat] = y[kVhat] + L[0] * innovation;
    dy[kVhat] =
        model_motion_.Acceleration(y[kXhat], y[kVhat], ev.u_obs, ev.hhat) + L[1] * innovation;
    dy[kObserverHysteresis] = T(0.0);
    dy[kObserverCorrection] = T(0.0);
    if (c.observer_drive == ObserverDrive::kReference) {
      dy[kObserverHysteresis] =
          HysteresisSlope(model_hyst_, ev.hhat, ScalarValue(ev.r_slope)) * ev.r_slope +
          L[2] * innovation;
    } else {
      dy[kObserverCorrection] = L[2] * innovation;
    }
    dy[kIntegral] = T(0.0);
    if (c.UsesPid()) {
      dy[kIntegral] = spec_.gains.ki * ev.e;
      if (c.Saturates()) {
        if (c.anti_windup == AntiWindup::kClamping) {
          const double push = ScalarValue(dy[kIntegral]);
          if ((ScalarValue(ev.u_cmd) > c.u_max_V && push > 0) ||
              (ScalarValue(ev.u_cmd) < c.u_min_V && push < 0))
            dy[kIntegral] = T(0.0);
        } else if (c.anti_windup == AntiWindup::kBackCalculation) {
          dy[kIntegral] += (ev.u_sat - ev.u_cmd) / TrackingTime();
        }
      }
    }
    dy[kDerivativeFilter] =
        c.derivative_filter_s > 0
            ? T((ev.derivative_input - y[kDerivativeFilter]) / c.derivative_filter_s)
            : T(0.0);
    dy[kAmplifier] = T(0.0);
    if (c.SlewLimited()) {
      dy[kAmplifier] = Clamp(T((ev.u_sat - y[kAmplifier]) / c.slew_tracking_s),
                             -c.slew_rate_V_per_s, c.slew_rate_V_per_s);
    }
    using std::abs;
    const T abs_e = abs(ev.e);
    for (int i = kFirstIndex; i < kDerivativeFilter; ++i) {
      const QuadraturePowers p = QuadratureIntegrand(i);
      double time_power = 1.0;
      for (int k = 0; k < p.time; ++k) time_power *= t;
      dy[i] = (p.output == 2 ? T(ev.e * ev.e) : abs_e) * time_power;
    }
  }

  T Hysteresis(const HysteresisFromAnchor<T>& path, const T& du) const {
    return freeze_memory_ ? path.anchor() : path(du);
  }
  T PlantHysteresis(const T& du) const {
    return freeze_memory_ ? h_path_.anchor() : h_path_(u_anchor_, du);
  }
  // The PI model's feedforward u_ff = P^-1[d u_ref] as the observer's hhat = d (u_ff - u_ref),
  // so that the command is u_ref + hhat / d as for Bouc-Wen.
  T InverseFeedforward(const T& r) const {
    const T& d = spec_.model.d_m_per_V;
    return d * (feedforward_.Output(T(d * r)) - r);
  }

  double TrackingTime() const {
    return pzt::TrackingTime(spec_.controller, ScalarValue(spec_.gains.ki),
                             ScalarValue(spec_.gains.kd));
  }

  Evaluation Evaluate(double t, Side side, const State& y,
                      bool with_plant_hysteresis = true) const {
    const auto& c = spec_.controller;
    const SignalSample ref = spec_.reference->At(t, side);
    Evaluation ev;
    ev.r = T(ref.value);
    ev.r_slope = T(ref.slope);
    const T x_V = y[kX] * inv_d_;
    ev.e = ev.r - x_V;
    // Derivative term: exact (reference slope and velocity state) or through the filter.
    ev.derivative_input = c.derivative_on == DerivativeOn::kError ? ev.e : T(-x_V);
    T derivative;
    if (c.derivative_filter_s > 0) {
      derivative = (ev.derivative_input - y[kDerivativeFilter]) / c.derivative_filter_s;
    } else {
      const T v_V = y[kV] * inv_d_;
      derivative = c.derivative_on == DerivativeOn::kError ? T(ref.slope - v_V) : T(-v_V);
    }
    T pid = T(0.0);
    if (c.UsesPid()) pid = spec_.gains.kp * ev.e + y[kIntegral] + spec_.gains.kd * derivative;
    const T base = c.mode == LoopMode::kPid ? T(0.0) : ev.r;
    const bool feedforward = c.UsesFeedforward();
    const T& correction = y[kObserverCorrection];
    auto command_for = [&](const T& hhat) {
      return feedforward ? T(base + hhat * inv_d_ + pid) : T(base + pid);
    };
    auto applied_for = [&](const T& u_sat) { return c.SlewLimited() ? y[kAmplifier] : u_sat; };

    if (c.observer_drive == ObserverDrive::kReference) {
      ev.u_obs = ev.r;
      ev.hhat = inverse_ ? InverseFeedforward(ev.r) : y[kObserverHysteresis];
      ev.u_cmd = command_for(ev.hhat);
      ev.u_sat = Clamp(ev.u_cmd, c.u_min_V, c.u_max_V);
      ev.u = applied_for(ev.u_sat);
    } else if (c.SlewLimited() || !feedforward) {
      // The applied voltage does not depend on hhat here: no algebraic loop.
      if (c.SlewLimited()) {
        ev.u = y[kAmplifier];
        ev.u_obs = ev.u;
        ev.hhat = Hysteresis(hhat_path_, T(ev.u_obs - u_obs_anchor_)) + correction;
        ev.u_cmd = command_for(ev.hhat);
        ev.u_sat = Clamp(ev.u_cmd, c.u_min_V, c.u_max_V);
      } else {
        ev.u_cmd = command_for(T(0.0));  // no feedforward: hhat is not part of the command
        ev.u_sat = Clamp(ev.u_cmd, c.u_min_V, c.u_max_V);
        ev.u = ev.u_sat;
        ev.u_obs = ev.u;
        ev.hhat = Hysteresis(hhat_path_, T(ev.u_obs - u_obs_anchor_)) + correction;
      }
    } else {
      // hhat depends on the applied voltage, which contains hhat / d: solve
      // q = H(anchor, u(q) - u_anchor) + correction by Newton's method. The contraction factor
      // is about alpha < 1, so a few iterations reach machine precision.
      T q = hhat_path_.anchor() + correction;
      for (int iteration = 0; iteration < 6; ++iteration) {
        const T u_cmd = command_for(q);
        const T u_sat = Clamp(u_cmd, c.u_min_V, c.u_max_V);
        const T du = u_sat - u_obs_anchor_;
        const T h_new = Hysteresis(hhat_path_, du);
        const bool saturated = ScalarValue(u_sat) != ScalarValue(u_cmd);
        const T slope =
            freeze_memory_ ? T(0.0) : HysteresisSlope(model_hyst_, h_new, ScalarValue(du));
        const T residual = q - h_new - correction;
        const T jacobian = saturated ? T(1.0) : T(1.0 - slope * inv_d_);
        q = q - residual / jacobian;
        if (std::abs(ScalarValue(residual)) < 1e-18) break;
      }
      ev.hhat = q;
      ev.u_cmd = command_for(q);
      ev.u_sat = Clamp(ev.u_cmd, c.u_min_V, c.u_max_V);
      ev.u = ev.u_sat;
      ev.u_obs = ev.u;
    }
    if (with_plant_hysteresis) ev.h = PlantHysteresis(T(ev.u - u_anchor_));
    return ev;
  }

  void Anchor(double t, Side side, State& y) {
    const Evaluation ev = Evaluate(t, side, y);
    h_path_.Reanchor(plant_hyst_, u_anchor_, T(ev.u - u_anchor_), ev.h);
    u_anchor_ = ev.u;
    if (inverse_) feedforward_.MoveTo(T(spec_.model.d_m_per_V * ev.r));
    hhat_path_ = HysteresisFromAnchor<T>(model_hyst_, ev.hhat);
    u_obs_anchor_ = ev.u_obs;
    y[kObserverCorrection] = T(0.0);
  }

  LoopSpec<T> spec_;
  HysteresisCoefficients<T> plant_hyst_, model_hyst_;
  T inv_d_;
  StageMotion<T> plant_motion_, model_motion_;
  double divergence_limit_m_;
  bool freeze_memory_ = false;
  // The hysteresis paths from their anchors (the values at the last accepted step's inputs).
  StageHysteresisPath<T> h_path_;
  HysteresisFromAnchor<T> hhat_path_;
  std::shared_ptr<const PlayOperator> inverse_;  // of the PI model, for its feedforward
  PlayPath<T> feedforward_;                      // the inverse's plays, anchored at d u_ref
  T u_anchor_ = T(0.0), u_obs_anchor_ = T(0.0);
};

}  // namespace pzt

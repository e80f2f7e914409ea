#pragma once
// The classical Bouc-Wen oscillator (a mass on a spring, a dashpot and a hysteretic spring):
//
//   m y'' + c y' + k y + z = u
//   z' = alpha y' - beta (gamma |y'| |z|^(nu-1) z + delta y' |z|^nu)
//
// u force [N], y displacement [m], z hysteretic restoring force [N]. It is the system of the
// Noel-Schoukens hysteretic benchmark (2016), whose parameters are the defaults below.
//
// beta, gamma and delta enter only as the products beta gamma and beta delta [1/m], so those
// are the parameters here: from any data, beta cannot be told apart from a rescaling of gamma
// and delta (Brunot et al. 2017 found correlations of 0.998-1.00 between their estimates).
//
// Dividing z' by y' gives dz/dy = alpha - (beta gamma sgn(y') sgn(z) + beta delta) |z|^nu: the
// hysteresis is rate independent in y. It is the kernel's Bouc-Wen update (hysteresis.hpp)
// with y as its input, gain alpha, and (beta gamma, beta delta) in the places of the stage's
// (beta, gamma); for nu = 1 it is exact over any monotone increment of y. y is a state here,
// not an input, so the system reports y as its memory input and the adaptive integrator ends
// steps at the reversals of y' (integrator.hpp).

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pzt/core/hysteresis.hpp"
#include "pzt/core/integrator.hpp"
#include "pzt/core/scalar.hpp"
#include "pzt/core/signals.hpp"
#include "pzt/models/band_limited_input.hpp"

namespace pzt {

// Templated so that Ceres can differentiate with respect to them. Defaults: the benchmark's
// truth (m 2, c 10, k 5e4, alpha 5e4, beta 1e3, gamma 0.8, delta -1.1, nu 1).
template <typename T>
struct OscillatorParameters {
  T m_kg = T(2.0);                  // mass [kg]
  T c_Ns_per_m = T(10.0);           // viscous damping [N s/m]
  T k_N_per_m = T(5e4);             // linear stiffness [N/m]
  T alpha_N_per_m = T(5e4);         // initial stiffness of the hysteretic force [N/m]
  T beta_gamma_per_m = T(800.0);    // beta * gamma [1/m]
  T beta_delta_per_m = T(-1100.0);  // beta * delta [1/m]
  double nu = 1.0;                  // exponent [-]; only 1 (the exact update) is supported

  template <typename U>
  OscillatorParameters<U> Cast() const {
    return {U(m_kg),
            U(c_Ns_per_m),
            U(k_N_per_m),
            U(alpha_N_per_m),
            U(beta_gamma_per_m),
            U(beta_delta_per_m),
            nu};
  }
};

using OscillatorParams = OscillatorParameters<double>;

// Throws InvalidArgument naming the first value that is not physical: all finite, m, k,
// alpha > 0, c >= 0, nu = 1.
void Validate(const OscillatorParams& params);

// Names in the order of JSON files and parameter vectors: m, c, k, alpha, beta_gamma,
// beta_delta (nu is fixed at 1 and not listed).
const std::vector<std::string>& OscillatorParameterNames();
double GetOscillatorParameter(const OscillatorParams& params, const std::string& name);
void SetOscillatorParameter(OscillatorParams& params, const std::string& name, double value);

// The model's tag in result files ("model": "bouc-wen-oscillator").
inline const char* kOscillatorModelTag = "bouc-wen-oscillator";
// {"m": .., "c": .., "k": .., "alpha": .., "beta_gamma": .., "beta_delta": ..} in SI units
// (kg, N s/m, N/m, N/m, 1/m, 1/m).
nlohmann::json OscillatorToJson(const OscillatorParams& params);
// Reads such an object or a fit file ({"model": "bouc-wen-oscillator", "parameters": {...}}).
// Missing parameters keep the benchmark's values; unknown keys, non-numbers, unphysical values
// and another model's tag are InputErrors naming the file and field.
OscillatorParams OscillatorFromJson(const nlohmann::json& j, const std::string& file);

// The oscillator as a System for Integrate() (integrator.hpp), driven by a band-limited force.
template <typename T>
class BoucWenOscillator : public SystemTypes<T, 2> {
 public:
  enum StateIndex { kY, kV, kCount };
  using typename SystemTypes<T, 2>::State;

  // `input` must outlive the system.
  BoucWenOscillator(const OscillatorParameters<T>& p, const BandLimitedInput& input,
                    double divergence_limit_m = 1.0)
      : p_(p),
        hyst_{p.alpha_N_per_m, p.beta_gamma_per_m, p.beta_delta_per_m, p.nu},
        inv_m_(T(1.0) / p.m_kg),
        input_(input),
        divergence_limit_m_(divergence_limit_m) {}

  // State {y0, v0} with hysteretic force z0 [N].
  State Initialize(const T& y0_m = T(0.0), const T& v0_m_per_s = T(0.0), const T& z0_N = T(0.0)) {
    y_anchor_ = y0_m;
    z_path_ = HysteresisFromAnchor<T>(hyst_, z0_N);
    return {y0_m, v0_m_per_s};
  }

  double Derivatives(double t, Side, const State& s, State& ds) const {
    const double u = input_.Value(t);
    ds[kY] = s[kV];
    ds[kV] = (u - p_.c_Ns_per_m * s[kV] - p_.k_N_per_m * s[kY] - Hysteresis(s[kY])) * inv_m_;
    return ScalarValue(s[kY]);
  }

  // z at displacement y, reached monotonically from the last accepted step.
  T Hysteresis(const T& y) const {
    if (ScalarValue(y) == ScalarValue(y_anchor_)) return z_path_.anchor();
    return z_path_(T(y - y_anchor_));
  }

  double MemoryInput(double, Side, const State& s) const { return ScalarValue(s[kY]); }
  int ActiveStates() const { return kCount; }
  void AcceptStep(double, State& s) {
    z_path_ = HysteresisFromAnchor<T>(hyst_, Hysteresis(s[kY]));
    y_anchor_ = s[kY];
  }
  void Restart(double, State&) {}  // the input is smooth: no breakpoints
  double NextBreakpoint(double) const { return kNoBreakpoint; }
  // Typical magnitudes at the benchmark's 50 N RMS: ~1 mm and ~0.3 m/s.
  double ErrorScale(int i) const { return i == kY ? 1e-3 : 0.3; }
  bool Diverged(const State& s) const {
    return !(std::abs(ScalarValue(s[kY])) <= divergence_limit_m_) ||
           !IsFiniteScalar(z_path_.anchor());
  }

 private:
  OscillatorParameters<T> p_;
  HysteresisCoefficients<T> hyst_;
  T inv_m_;
  const BandLimitedInput& input_;
  T y_anchor_ = T(0.0);
  HysteresisFromAnchor<T> z_path_;  // z from its value at the last accepted step's y
  double divergence_limit_m_;
};

// Runge-Kutta 4 from state s at t0 over samples - 1 sample intervals, `substeps` equal steps
// each, calling on_sample(i, s) at t0 + i interval. A step over which y' changes sign is taken
// again to end at the reversal (located on the cubic Hermite of y through the step's ends), so
// the exact update of z never spans a kink and the method keeps its fourth order. Unlike the
// adaptive Dormand-Prince, the steps do not depend on the parameters: the output is a smooth
// function of them, and Jets follow the same steps as values, which is what a least-squares
// fit needs. The Jets do not see that the cut times move with the parameters: their
// derivatives are within ~3e-4 (4 steps per sample) of the output's on the benchmark's force.
template <typename T, class OnSample>
IntegrationStats IntegrateOscillatorFixedStep(BoucWenOscillator<T>& system,
                                              typename BoucWenOscillator<T>::State& s, double t0,
                                              double interval_s, size_t samples, int substeps,
                                              OnSample&& on_sample) {
  using System = BoucWenOscillator<T>;
  using State = typename System::State;
  IntegrationStats stats;
  stats.method = IntegratorMethod::kRungeKutta4;  // what simulate --json reports
  State k1, k2, k3, k4, tmp, next;
  auto rk4 = [&](double t, double h) {
    system.Derivatives(t, Side::kRight, s, k1);
    for (int i = 0; i < System::kStates; ++i) tmp[i] = s[i] + (0.5 * h) * k1[i];
    system.Derivatives(t + 0.5 * h, Side::kRight, tmp, k2);
    for (int i = 0; i < System::kStates; ++i) tmp[i] = s[i] + (0.5 * h) * k2[i];
    system.Derivatives(t + 0.5 * h, Side::kRight, tmp, k3);
    for (int i = 0; i < System::kStates; ++i) tmp[i] = s[i] + h * k3[i];
    system.Derivatives(t + h, Side::kRight, tmp, k4);
    for (int i = 0; i < System::kStates; ++i)
      next[i] = s[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    stats.derivative_evaluations += 4;
  };
  const auto finish = [&](IntegrationStatus status, double t) {
    stats.status = status;
    stats.t_end_s = t;
    return stats;
  };
  if (samples == 0) return finish(IntegrationStatus::kSuccess, t0);
  on_sample(size_t{0}, s);
  bool after_reversal = false;  // y' ~ 0 there, its sign meaningless
  for (size_t i = 1; i < samples; ++i) {
    const double start = t0 + interval_s * double(i - 1);
    double t = start;
    for (int j = 1; j <= substeps; ++j) {
      const double end = j == substeps ? t0 + interval_s * double(i)
                                       : start + interval_s * double(j) / double(substeps);
      while (t < end) {
        double h = end - t;
        rk4(t, h);
        const double v0 = ScalarValue(s[System::kV]), v1 = ScalarValue(next[System::kV]);
        bool cut = false;
        if (!after_reversal && v0 * v1 < 0) {
          const double th = detail::ReversalFraction(ScalarValue(s[System::kY]),
                                                     ScalarValue(next[System::kY]), v0, v1, h);
          if (th > 1e-3 && th < 1.0 - 1e-3) {
            h *= th;
            rk4(t, h);
            cut = true;
            ++stats.reversals;
          }
        }
        after_reversal = cut;
        s = next;
        t = cut ? t + h : end;
        ++stats.steps;
        system.AcceptStep(t, s);
        if (system.Diverged(s)) return finish(IntegrationStatus::kDiverged, t);
      }
    }
    on_sample(i, s);
  }
  return finish(IntegrationStatus::kSuccess, t0 + interval_s * double(samples - 1));
}

// How SimulateOscillator integrates. Dormand-Prince is the method that ends steps at the
// reversals of y' (where the exact update of z has its kinks); fixed_substeps > 0 selects
// IntegrateOscillatorFixedStep instead (what the fits use).
struct OscillatorSimulationOptions {
  IntegratorOptions integrator = DefaultIntegrator();
  int fixed_substeps = 0;  // Runge-Kutta 4 steps per sample interval; 0: the adaptive method
  double divergence_limit_m = 1.0;  // |y| beyond this is a diverged run
  void Validate() const;

  // Dormand-Prince at relative and absolute tolerance 1e-8 (absolute against 1 mm and
  // 0.3 m/s): ~1e-10 m from the 1e-12 solution on the benchmark's multisine.
  static IntegratorOptions DefaultIntegrator() {
    IntegratorOptions o;
    o.method = IntegratorMethod::kDormandPrince45;
    o.relative_tolerance = 1e-8;
    o.absolute_tolerance = 1e-8;
    return o;
  }
};

struct OscillatorInitialState {
  double y_m = 0.0, v_m_per_s = 0.0, z_N = 0.0;  // default: at rest, no hysteretic force
};

// Simulates from input.t0_s() over `samples` sample intervals of the input (more than the
// input's length continues it by its extension) and calls on_sample(i, y, v, z) at every
// sample time t0 + i interval. Returns the integrator's statistics; anything but kSuccess means
// fewer than `samples` calls.
template <typename T, class OnSample>
IntegrationStats SimulateOscillator(const OscillatorParameters<T>& params,
                                    const BandLimitedInput& input, size_t samples,
                                    const OscillatorSimulationOptions& options,
                                    const OscillatorInitialState& initial, OnSample&& on_sample) {
  BoucWenOscillator<T> system(params, input, options.divergence_limit_m);
  auto state = system.Initialize(T(initial.y_m), T(initial.v_m_per_s), T(initial.z_N));
  OutputSchedule schedule;
  schedule.interval_s = input.interval_s();
  const double t0 = input.t0_s();
  const double t1 = t0 + input.interval_s() * double(samples - 1);
  if (options.fixed_substeps > 0)
    return IntegrateOscillatorFixedStep(
        system, state, t0, input.interval_s(), samples, options.fixed_substeps,
        [&](size_t i, const typename BoucWenOscillator<T>::State& s) {
          on_sample(i, s[BoucWenOscillator<T>::kY], s[BoucWenOscillator<T>::kV],
                    system.Hysteresis(s[BoucWenOscillator<T>::kY]));
        });
  size_t next = 0;
  return Integrate(system, state, t0, t1, options.integrator, schedule,
                   [&](double, Side, const typename BoucWenOscillator<T>::State& s) {
                     if (next < samples)
                       on_sample(next++, s[BoucWenOscillator<T>::kY], s[BoucWenOscillator<T>::kV],
                                 system.Hysteresis(s[BoucWenOscillator<T>::kY]));
                   });
}

}  // namespace pzt

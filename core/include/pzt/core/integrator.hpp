#pragma once
// Explicit Runge-Kutta integration of a system with breakpoints and memory.
//
// A System provides:
//   using Scalar; static constexpr int kStates; using State = std::array<Scalar, kStates>;
//   int ActiveStates() const;                // states [0, active) evolve; the rest stay put
//   double Derivatives(double t, Side side, const State& y, State& dy) const;
//                                            // returns the memory input (see below)
//   double MemoryInput(double t, Side side, const State& y) const;
//   void AcceptStep(double t, State& y);     // a step ended at t (left limit): fold memory
//   void Restart(double t, State& y);        // continue from breakpoint t (right limit)
//   double NextBreakpoint(double t) const;   // first breakpoint > t, or infinity
//   double ErrorScale(int i) const;          // typical magnitude of state i, for tolerances
//   bool Diverged(const State& y) const;
// Steps land exactly on breakpoints, so jumps of the inputs are applied where they happen.
//
// The memory input is the scalar a rate-independent memory (hysteresis) follows. Such a memory
// has a kink wherever its input reverses, which the error estimate cannot see, so the adaptive
// method also ends steps at reversals: when a stage's input leaves the range spanned by the
// step's end points, the extremum is located on the dense output and the step is shortened to
// end there.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "pzt/core/errors.hpp"
#include "pzt/core/scalar.hpp"
#include "pzt/core/signals.hpp"

namespace pzt {

enum class IntegratorMethod {
  kDormandPrince45,  // adaptive, error per step controlled by the tolerances
  kRungeKutta4,      // fixed step fixed_step_s, shortened to land on breakpoints and outputs
};

struct IntegratorOptions {
  IntegratorMethod method = IntegratorMethod::kDormandPrince45;
  // Dormand-Prince: a step is accepted when the RMS over states of
  // |local error_i| / (absolute_tolerance * scale_i + relative_tolerance * |y_i|) <= 1.
  double relative_tolerance = 1e-7;
  double absolute_tolerance = 1e-7;
  // Weight of the previous error in the PI step-size controller (Gustafsson). 0.08 rather than
  // DOPRI5's 0.04: closed stage loops are stiffness-limited, and 0.08 cuts rejected steps from
  // ~20 % to ~2 % on the hybrid step.
  double pi_beta = 0.08;
  double initial_step_s = 0.0;  // 0: chosen from the initial derivatives
  double max_step_s = std::numeric_limits<double>::infinity();
  double min_step_s = 1e-15;    // below this an adaptive run stops with kStepTooSmall
  double fixed_step_s = 1e-5;   // Runge-Kutta 4 step [s]
  long max_steps = 50'000'000;  // guard against runaway runs

  void Validate() const;
};

enum class IntegrationStatus { kSuccess, kDiverged, kStepLimit, kStepTooSmall };
std::string IntegrationStatusName(IntegrationStatus status);

struct IntegrationStats {
  IntegrationStatus status = IntegrationStatus::kSuccess;
  double t_end_s = 0.0;  // time reached
  long steps = 0;
  long rejected_steps = 0;
  long derivative_evaluations = 0;
  long reversals = 0;  // steps shortened to end at a reversal of the memory input
};

// When the output callback is called: at t0, then every interval_s (through dense output for
// Dormand-Prince), or after every accepted step; and at t1.
struct OutputSchedule {
  double interval_s = 0.0;  // 0: no uniform grid
  bool every_step = false;
};

namespace detail {

// Adds (err / (atol + rtol max(|y0|, |y1|)))^2 of one component to sums[0] (values) or
// sums[1] (derivative parts of a Jet), counting them in counts[].
template <typename T>
void AddScaledError(const T& err, const T& y0, const T& y1, double atol, double rtol,
                    bool derivative, double* sums, int* counts) {
  if constexpr (std::is_arithmetic_v<T>) {
    const double sc = atol + rtol * std::max(std::abs(y0), std::abs(y1));
    const double r = err / sc;
    sums[derivative] += r * r;
    ++counts[derivative];
  } else {
    AddScaledError(err.a, y0.a, y1.a, atol, rtol, derivative, sums, counts);
    for (int j = 0; j < static_cast<int>(err.v.size()); ++j)
      AddScaledError(err.v[j], y0.v[j], y1.v[j], atol, rtol, true, sums, counts);
  }
}

// RMS over states of the scaled local error. For Jets the derivative parts are controlled too
// (the larger of the two RMS norms counts): the steps of a closed stage loop are limited by
// stability, and sensitivities left out of the error control grow without bound at the
// stability edge even while the values stay accurate.
template <class State, size_t N>
double ScaledErrorNorm(const std::array<double, N>& absolute_tolerance, double relative_tolerance,
                       const State& y0, const State& y1, const State& err, int n) {
  double sums[2] = {0.0, 0.0};
  int counts[2] = {0, 0};
  for (int i = 0; i < n; ++i)
    AddScaledError(err[i], y0[i], y1[i], absolute_tolerance[i], relative_tolerance, false, sums,
                   counts);
  const double values = std::sqrt(sums[0] / std::max(1, counts[0]));
  const double derivatives = std::sqrt(sums[1] / std::max(1, counts[1]));
  return std::max(values, derivatives);
}

template <class State>
bool AllFinite(const State& y) {
  for (const auto& v : y)
    if (!IsFiniteScalar(v)) return false;
  return true;
}

}  // namespace detail

// Integrates sys from t0 to t1, starting from y (updated in place). on_output(t, side, y) is
// called before the memory of the step is folded, so it may evaluate the system at t.
template <class System, class OutputFn>
IntegrationStats Integrate(System& sys, typename System::State& y, double t0, double t1,
                           const IntegratorOptions& opt, const OutputSchedule& schedule,
                           OutputFn&& on_output) {
  using State = typename System::State;
  const int n = sys.ActiveStates();
  IntegrationStats stats;
  double t = t0;
  on_output(t, Side::kRight, y);
  double next_output = schedule.interval_s > 0 ? t0 + schedule.interval_s : kNoBreakpoint;
  long output_index = 1;
  auto advance_output = [&] {
    ++output_index;
    next_output = t0 + schedule.interval_s * static_cast<double>(output_index);
  };
  // Time tolerance for landing on breakpoints and outputs.
  const double t_eps = 1e-12 * std::max(1.0, std::abs(t1));
  double breakpoint = sys.NextBreakpoint(t);
  State k1, k2, k3, k4, k5, k6, k7, ytmp = y, ynew = y;
  Side side = Side::kRight;  // side of the inputs at the start of the step

  auto finish = [&](IntegrationStatus status) {
    stats.status = status;
    stats.t_end_s = t;
    return stats;
  };
  auto end_of_step = [&](double t_new, Side* next_side) {
    // Snap onto breakpoints and the final time so no sliver steps follow.
    if (std::abs(t_new - breakpoint) <= t_eps) t_new = breakpoint;
    if (std::abs(t_new - t1) <= t_eps) t_new = t1;
    *next_side = (t_new == breakpoint) ? Side::kLeft : Side::kRight;
    return t_new;
  };

  if (opt.method == IntegratorMethod::kRungeKutta4) {
    while (t < t1) {
      if (stats.steps >= opt.max_steps) return finish(IntegrationStatus::kStepLimit);
      double h = std::min({opt.fixed_step_s, t1 - t, breakpoint - t});
      if (schedule.interval_s > 0) h = std::min(h, next_output - t);
      const double t_mid = t + 0.5 * h;
      sys.Derivatives(t, side, y, k1);
      for (int i = 0; i < n; ++i) ytmp[i] = y[i] + (0.5 * h) * k1[i];
      sys.Derivatives(t_mid, Side::kRight, ytmp, k2);
      for (int i = 0; i < n; ++i) ytmp[i] = y[i] + (0.5 * h) * k2[i];
      sys.Derivatives(t_mid, Side::kRight, ytmp, k3);
      for (int i = 0; i < n; ++i) ytmp[i] = y[i] + h * k3[i];
      Side end_side;
      const double t_new = end_of_step(t + h, &end_side);
      sys.Derivatives(t_new, Side::kLeft, ytmp, k4);
      for (int i = 0; i < n; ++i) y[i] += (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
      stats.derivative_evaluations += 4;
      ++stats.steps;
      t = t_new;
      const bool on_output_time = schedule.interval_s > 0 && std::abs(t - next_output) <= t_eps;
      if (on_output_time || schedule.every_step || t == t1) on_output(t, Side::kLeft, y);
      if (on_output_time) advance_output();
      sys.AcceptStep(t, y);
      if (!detail::AllFinite(y) || sys.Diverged(y)) return finish(IntegrationStatus::kDiverged);
      side = Side::kRight;
      if (end_side == Side::kLeft && t < t1) {
        sys.Restart(t, y);
        breakpoint = sys.NextBreakpoint(t);
      }
    }
    return finish(IntegrationStatus::kSuccess);
  }

  // Dormand-Prince 5(4) with FSAL, PI step-size control and dense output (Hairer, Norsett &
  // Wanner, Solving ODEs I, 2nd ed., section II.5 and code DOPRI5).
  constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
  constexpr double a21 = 1.0 / 5;
  constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
  constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
  constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                   a54 = -212.0 / 729;
  constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                   a65 = -5103.0 / 18656;
  constexpr double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192, a75 = -2187.0 / 6784,
                   a76 = 11.0 / 84;
  constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                   e6 = 22.0 / 525, e7 = -1.0 / 40;
  constexpr double d1 = -12715105075.0 / 11282082432, d3 = 87487479700.0 / 32700410799,
                   d4 = -10690763975.0 / 1880347072, d5 = 701980252875.0 / 199316789632,
                   d6 = -1453857185.0 / 822651844, d7 = 69997945.0 / 29380423;

  std::array<double, 7> stage_input;  // memory input at the stages, in time order
  stage_input[0] = sys.Derivatives(t, side, y, k1);
  stats.derivative_evaluations += 1;
  double h = opt.initial_step_s;
  if (h <= 0) {
    double dy = 0, yy = 0;
    for (int i = 0; i < n; ++i) {
      const double sc = opt.absolute_tolerance * sys.ErrorScale(i) +
                        opt.relative_tolerance * std::abs(ScalarValue(y[i]));
      dy += std::pow(ScalarValue(k1[i]) / sc, 2);
      yy += std::pow(ScalarValue(y[i]) / sc, 2);
    }
    dy = std::sqrt(dy / n);
    yy = std::sqrt(yy / n);
    h = (dy < 1e-5 || yy < 1e-5) ? 1e-6 : 0.01 * yy / dy;
    h = std::min(h, 1e-3 * (t1 - t0));
  }
  double fac_old = 1e-4;
  bool last_rejected = false;
  State err = y;
  std::array<double, System::kStates> atol{};
  for (int i = 0; i < n; ++i) atol[i] = opt.absolute_tolerance * sys.ErrorScale(i);
  State r1, r2, r3, r4, r5, ydense = y;
  bool shortened_at_reversal = false;
  // Rate of the memory input at the start of the step, by a forward difference.
  auto input_rate_at_start = [&] {
    const double eps = 1e-4 * std::max(h, 1e-12);
    for (int i = 0; i < n; ++i) ytmp[i] = y[i] + eps * k1[i];
    return (sys.MemoryInput(t + eps, Side::kRight, ytmp) - stage_input[0]) / eps;
  };
  double input_rate_start = input_rate_at_start();
  auto dense_coefficients = [&] {
    for (int i = 0; i < n; ++i) {
      r1[i] = y[i];
      r2[i] = ynew[i] - y[i];
      r3[i] = h * k1[i] - r2[i];
      r4[i] = r2[i] - h * k7[i] - r3[i];
      r5[i] = h * (d1 * k1[i] + d3 * k3[i] + d4 * k4[i] + d5 * k5[i] + d6 * k6[i] + d7 * k7[i]);
    }
  };
  auto dense_state = [&](double th) {
    const double th1 = 1.0 - th;
    for (int i = 0; i < n; ++i)
      ydense[i] = r1[i] + th * (r2[i] + th1 * (r3[i] + th * (r4[i] + th1 * r5[i])));
    return ydense;
  };

  while (t < t1) {
    if (stats.steps + stats.rejected_steps >= opt.max_steps)
      return finish(IntegrationStatus::kStepLimit);
    h = std::min(h, opt.max_step_s);
    bool hits_breakpoint = false;
    if (t + h >= breakpoint - t_eps) {
      h = breakpoint - t;
      hits_breakpoint = true;
    }
    if (t + h >= t1 - t_eps) h = t1 - t;
    if (h < opt.min_step_s) return finish(IntegrationStatus::kStepTooSmall);
    // Stages. Those at the end of the step see the inputs' left limit at a breakpoint.
    const Side end_input_side = hits_breakpoint ? Side::kLeft : Side::kRight;
    for (int i = 0; i < n; ++i) ytmp[i] = y[i] + (h * a21) * k1[i];
    stage_input[1] = sys.Derivatives(t + c2 * h, Side::kRight, ytmp, k2);
    for (int i = 0; i < n; ++i) ytmp[i] = y[i] + h * (a31 * k1[i] + a32 * k2[i]);
    stage_input[2] = sys.Derivatives(t + c3 * h, Side::kRight, ytmp, k3);
    for (int i = 0; i < n; ++i) ytmp[i] = y[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
    stage_input[3] = sys.Derivatives(t + c4 * h, Side::kRight, ytmp, k4);
    for (int i = 0; i < n; ++i)
      ytmp[i] = y[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
    stage_input[4] = sys.Derivatives(t + c5 * h, Side::kRight, ytmp, k5);
    for (int i = 0; i < n; ++i)
      ytmp[i] = y[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
    stage_input[5] = sys.Derivatives(t + h, end_input_side, ytmp, k6);
    for (int i = 0; i < n; ++i)
      ynew[i] = y[i] + h * (a71 * k1[i] + a73 * k3[i] + a74 * k4[i] + a75 * k5[i] + a76 * k6[i]);
    stage_input[6] = sys.Derivatives(t + h, end_input_side, ynew, k7);
    stats.derivative_evaluations += 6;
    for (int i = 0; i < n; ++i)
      err[i] = h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
    double err_norm = detail::ScaledErrorNorm(atol, opt.relative_tolerance, y, ynew, err, n);
    if (!std::isfinite(err_norm)) err_norm = 1e10;
    // PI controller: safety 0.9, step ratio within [0.1, 5].
    const double fac11 = std::pow(std::max(err_norm, 1e-300), 0.2 - 0.75 * opt.pi_beta);
    double input_rate_end = 0.0;
    if (err_norm <= 1.0) {
      // Sign of the input's rate at the end of the step, by a backward difference inside it.
      const double eps = 1e-4 * h;
      for (int i = 0; i < n; ++i) ytmp[i] = ynew[i] - eps * k7[i];
      input_rate_end = (stage_input[6] - sys.MemoryInput(t + h - eps, Side::kRight, ytmp)) / eps;
    }
    if (err_norm <= 1.0 && !shortened_at_reversal && input_rate_start * input_rate_end < 0) {
      // The input reverses inside the step. Its extremum is where the cubic Hermite
      // interpolant of the input (values and rates at both ends) has zero slope; the rates
      // have opposite signs, so bisection on the slope finds it.
      const double m0 = input_rate_start * h, m1 = input_rate_end * h;
      const double u0 = stage_input[0], u1 = stage_input[6];
      auto slope = [&](double th) {
        return (6 * th * th - 6 * th) * (u0 - u1) + (3 * th * th - 4 * th + 1) * m0 +
               (3 * th * th - 2 * th) * m1;
      };
      double a = 0.0, b = 1.0;
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (a + b);
        if ((slope(mid) > 0) == (m0 > 0))
          a = mid;
        else
          b = mid;
      }
      const double th = 0.5 * (a + b);
      if (th > 1e-3 && th < 1.0 - 1e-3) {
        h *= th;
        shortened_at_reversal = true;
        ++stats.reversals;
        continue;
      }
    }
    if (err_norm <= 1.0) {
      double fac = fac11 / std::pow(fac_old, opt.pi_beta);
      fac = std::clamp(fac / 0.9, 0.2, 10.0);
      double h_new = h / fac;
      fac_old = std::max(err_norm, 1e-4);
      if (last_rejected) h_new = std::min(h_new, h);
      last_rejected = false;
      Side end_side;
      const double t_old = t;
      const double t_new = end_of_step(t + h, &end_side);
      // Dense output on the uniform grid inside (t_old, t_new].
      if (schedule.interval_s > 0 && next_output <= t_new + t_eps) {
        dense_coefficients();
        while (next_output <= t_new + t_eps && next_output <= t1 + t_eps) {
          if (std::abs(next_output - t_new) <= t_eps) break;  // reported at the step end
          on_output(next_output, Side::kRight, dense_state((next_output - t_old) / h));
          advance_output();
        }
      }
      y = ynew;
      k1 = k7;
      stage_input[0] = stage_input[6];
      // After a step that ended at an extremum the rate is ~0 and its sign meaningless.
      input_rate_start = shortened_at_reversal ? 0.0 : input_rate_end;
      t = t_new;
      ++stats.steps;
      const bool on_output_time = schedule.interval_s > 0 && std::abs(t - next_output) <= t_eps;
      if (on_output_time || schedule.every_step || t == t1) on_output(t, Side::kLeft, y);
      if (on_output_time) advance_output();
      sys.AcceptStep(t, y);
      if (!detail::AllFinite(y) || sys.Diverged(y)) return finish(IntegrationStatus::kDiverged);
      if (end_side == Side::kLeft && t < t1) {
        sys.Restart(t, y);
        breakpoint = sys.NextBreakpoint(t);
        stage_input[0] = sys.Derivatives(t, Side::kRight, y, k1);  // inputs may jump: no FSAL
        ++stats.derivative_evaluations;
        input_rate_start = input_rate_at_start();
      }
      h = h_new;
      shortened_at_reversal = false;
    } else {
      shortened_at_reversal = false;
      h /= std::min(5.0, fac11 / 0.9);
      last_rejected = true;
      ++stats.rejected_steps;
    }
  }
  return finish(IntegrationStatus::kSuccess);
}

}  // namespace pzt

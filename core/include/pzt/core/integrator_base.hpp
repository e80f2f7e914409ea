#pragma once
// What every integration method shares: options, statistics, the output schedule, the scaled
// error norm (values and Jet derivative parts), and StepSequence, the bookkeeping of a run
// (landing on breakpoints and outputs, the step-end sequence, divergence, restarts).
// The methods themselves are one class each (runge_kutta4.hpp, dormand_prince45.hpp,
// rosenbrock34.hpp) with Integrate(run, options) taking the StepSequence `run` that
// integrator.hpp creates; integrator.hpp documents the System concept and dispatches.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "pzt/core/named_values.hpp"
#include "pzt/core/scalar.hpp"
#include "pzt/core/signals.hpp"

namespace pzt {

enum class IntegratorMethod {
  kDormandPrince45,  // adaptive, explicit, order 5(4); steps limited by the loop's fast poles
  kRosenbrock34,     // adaptive, linearly implicit (not limited by stiffness), order 3(2)
  kRungeKutta4,      // fixed step fixed_step_s, shortened to land on breakpoints and outputs
  // Adaptive, exact on the loop's linear part (exponential_collocation.hpp), for loops that
  // are affine apart from the plant's hysteresis, with no breakpoint inside the horizon and no
  // uniform output grid; anything else runs Dormand-Prince (IntegrationStats::method says
  // which ran). Opt-in: its error has a floor near 3e-8 relative (docs/model.md).
  kExponentialCollocation,
};

// Parse throws InvalidArgument naming the valid values (in this order).
inline constexpr NamedValue<IntegratorMethod> kIntegratorMethodNames[] = {
    {IntegratorMethod::kExponentialCollocation, "expcol"},
    {IntegratorMethod::kDormandPrince45, "dp45"},
    {IntegratorMethod::kRosenbrock34, "ros34"},
    {IntegratorMethod::kRungeKutta4, "rk4"}};
std::string IntegratorMethodName(IntegratorMethod method);
IntegratorMethod ParseIntegratorMethod(const std::string& name);

struct IntegratorOptions {
  // Exponential collocation where it applies (an affine loop, a piecewise-constant reference,
  // no output grid; doubles and Jets), else Dormand-Prince; IntegrationStats::method says.
  IntegratorMethod method = IntegratorMethod::kExponentialCollocation;
  // Adaptive methods: a step is accepted when the RMS over states of
  // |local error_i| / (absolute_tolerance * scale_i + relative_tolerance * |y_i|) <= 1.
  double relative_tolerance = 1e-7;
  double absolute_tolerance = 1e-7;
  // Weight of the previous error in the PI step-size controller (Gustafsson). 0.08 rather than
  // DOPRI5's 0.04: closed stage loops are stiffness-limited for Dormand-Prince, and 0.08 cuts
  // its rejected steps from ~20 % to ~2 % on the hybrid step.
  double pi_beta = 0.08;
  double initial_step_s = 0.0;  // 0: chosen from the initial derivatives
  double max_step_s = std::numeric_limits<double>::infinity();
  double min_step_s = 1e-15;    // below this an adaptive run stops with kStepTooSmall
  double fixed_step_s = 1e-5;   // Runge-Kutta 4 step [s]
  long max_steps = 50'000'000;  // guard against runaway runs

  void Validate() const;
};

enum class IntegrationStatus { kSuccess, kDiverged, kStepLimit, kStepTooSmall };
inline constexpr NamedValue<IntegrationStatus> kIntegrationStatusNames[] = {
    {IntegrationStatus::kSuccess, "success"},
    {IntegrationStatus::kDiverged, "diverged"},
    {IntegrationStatus::kStepLimit, "step-limit"},
    {IntegrationStatus::kStepTooSmall, "step-too-small"}};
std::string IntegrationStatusName(IntegrationStatus status);

struct IntegrationStats {
  IntegrationStatus status = IntegrationStatus::kSuccess;
  IntegratorMethod method = IntegratorMethod::kDormandPrince45;  // the method that ran
  double t_end_s = 0.0;                                          // time reached
  long steps = 0;
  long rejected_steps = 0;
  long derivative_evaluations = 0;
  long jacobians = 0;  // Jacobian evaluations (Rosenbrock)
  long reversals = 0;  // steps shortened to end at a reversal of the memory input
  // Exponential collocation: steps of its shortest length (2^-28 of a segment) accepted with a
  // reversal of the memory input inside, whose kink the step's quartic memory smooths over
  // (large voltages ringing within nanoseconds).
  long reversals_inside_shortest_steps = 0;
};

// QuadraturePowers: a quadrature state's integrand t^time |q|^output of an output q (time
// 0..kMaxIndexTimePower, output 1 or 2), the form the exponential method integrates exactly
// along a step.
// OutputSchedule (below): when the output callback is called: at t0, then every interval_s
// (through dense output for the adaptive methods), or after every accepted step; and at t1.
struct QuadraturePowers {
  int time = 0;
  int output = 1;
};

struct OutputSchedule {
  double interval_s = 0.0;  // 0: no uniform grid
  bool every_step = false;
};

namespace detail {

// Adds (err / (atol + rtol max(|y0|, |y1|)))^2 of one component to sums[0] (its value) and
// sums[1] (the derivative parts of a Jet), counting them in counts[].
template <typename T>
void AddScaledError(const T& err, const T& y0, const T& y1, double atol, double rtol, double* sums,
                    int* counts) {
  for (int p = 0; p < kScalarParts<T>; ++p) {
    const double sc =
        atol + rtol * std::max(std::abs(ScalarPart(y0, p)), std::abs(ScalarPart(y1, p)));
    const double r = ScalarPart(err, p) / sc;
    sums[p > 0] += r * r;
    ++counts[p > 0];
  }
}

// RMS over states of the scaled local error. For Jets the derivative parts are controlled too
// (the larger of the two RMS norms counts): the steps of a closed stage loop are limited by
// stability, and sensitivities left out of the error control grow without bound at the
// stability edge even while the values stay accurate. States whose error scale is infinite
// (System::ErrorScale) are integrated but do not count.
template <class State, size_t N>
double ScaledErrorNorm(const std::array<double, N>& absolute_tolerance, double relative_tolerance,
                       const State& y0, const State& y1, const State& err, int n) {
  double sums[2] = {0.0, 0.0};
  int counts[2] = {0, 0};
  for (int i = 0; i < n; ++i)
    if (std::isfinite(absolute_tolerance[i]))  // an infinite error scale: not controlled
      AddScaledError(err[i], y0[i], y1[i], absolute_tolerance[i], relative_tolerance, sums, counts);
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

// A first step size from the initial derivatives (Hairer, Norsett & Wanner, II.4), at most a
// thousandth of the horizon.
template <class System, class State>
double InitialStep(const System& sys, const State& y, const State& dy, double span_s,
                   const IntegratorOptions& opt) {
  if (opt.initial_step_s > 0) return opt.initial_step_s;
  int n = 0;
  double d = 0, yy = 0;
  for (int i = 0; i < sys.ActiveStates(); ++i) {
    if (!std::isfinite(sys.ErrorScale(i))) continue;  // not controlled
    ++n;
    const double sc = opt.absolute_tolerance * sys.ErrorScale(i) +
                      opt.relative_tolerance * std::abs(ScalarValue(y[i]));
    d += std::pow(ScalarValue(dy[i]) / sc, 2);
    yy += std::pow(ScalarValue(y[i]) / sc, 2);
  }
  d = std::sqrt(d / n);
  yy = std::sqrt(yy / n);
  const double h = (d < 1e-5 || yy < 1e-5) ? 1e-6 : 0.01 * yy / d;
  return std::min(h, 1e-3 * span_s);
}

// The memory input's rate at t from the state's derivative dy there, by a one-sided difference
// of length eps (forward for eps > 0, backward for eps < 0); u is the input at t.
template <class System, class State>
double MemoryInputRate(const System& sys, double t, const State& y, const State& dy, double u,
                       double eps, State& scratch) {
  const int n = sys.ActiveStates();
  for (int i = 0; i < n; ++i) scratch[i] = y[i] + eps * dy[i];
  return (sys.MemoryInput(t + eps, Side::kRight, scratch) - u) / eps;
}

// Where in a step of length h the memory input, u0 with rate rate0 at the start and u1 with
// rate1 at the end (rates of opposite signs), has its extremum: the zero of the slope of their
// cubic Hermite interpolant, by bisection. Returned as a fraction of h.
inline double ReversalFraction(double u0, double u1, double rate0, double rate1, double h) {
  const double m0 = rate0 * h, m1 = rate1 * h;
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
  return 0.5 * (a + b);
}

}  // namespace detail

// The type members of the System concept (integrator.hpp) for a system of `count` states of
// scalar T; a system derives from it and names its states in an enum.
template <typename T, int count>
struct SystemTypes {
  using Scalar = T;
  static constexpr int kStates = count;
  using State = std::array<T, count>;
};

// The bookkeeping every method shares. It reports t0, clips steps to the next breakpoint and
// the final time, and ends each accepted step the same way: snap onto breakpoints and t1, dense
// outputs inside the step, the output at its end, the system's AcceptStep (before which the
// output callback may still evaluate the system at t), the divergence check, and at a
// breakpoint the system's Restart.
template <class System, class OutputFn>
class StepSequence {
 public:
  using SystemType = System;
  using State = typename System::State;
  enum class StepEnd { kContinue, kRestarted, kDiverged };

  StepSequence(System& sys, State& y, double t0, double t1, const OutputSchedule& schedule,
               OutputFn& on_output)
      : sys_(sys),
        y_(y),
        t0_(t0),
        t1_(t1),
        t_(t0),
        schedule_(schedule),
        on_output_(on_output),
        t_eps_(1e-12 * std::max(1.0, std::abs(t1))),
        breakpoint_(sys.NextBreakpoint(t0)),
        next_output_(schedule.interval_s > 0 ? t0 + schedule.interval_s : kNoBreakpoint) {
    on_output_(t_, Side::kRight, y_);
  }

  System& system() { return sys_; }
  State& state() { return y_; }  // the state at t(); Accept overwrites it
  double t() const { return t_; }
  double span_s() const { return t1_ - t0_; }
  double remaining_s() const { return t1_ - t_; }
  bool Done() const { return t_ >= t1_; }
  IntegrationStats& stats() { return stats_; }

  // h shortened to end on the next breakpoint or t1 (and with stop_at_outputs on the next
  // output time) when it would reach them; *at_breakpoint says whether it ends on a breakpoint.
  double Clip(double h, bool stop_at_outputs, bool* at_breakpoint) const {
    *at_breakpoint = false;
    if (t_ + h >= breakpoint_ - t_eps_) {
      h = breakpoint_ - t_;
      *at_breakpoint = true;
    }
    if (stop_at_outputs && schedule_.interval_s > 0) h = std::min(h, next_output_ - t_);
    if (t_ + h >= t1_ - t_eps_) h = t1_ - t_;
    return h;
  }

  // Before each try of an adaptive step: false, with the status to finish with, at the step
  // limit or when h, clipped to max_step_s, the next breakpoint and t1 (*at_breakpoint says
  // whether it ends on a breakpoint), is shorter than min_step_s.
  bool BeginStep(const IntegratorOptions& opt, double* h, bool* at_breakpoint,
                 IntegrationStatus* stop) const {
    if (stats_.steps + stats_.rejected_steps >= opt.max_steps) {
      *stop = IntegrationStatus::kStepLimit;
      return false;
    }
    *h = Clip(std::min(*h, opt.max_step_s), /*stop_at_outputs=*/false, at_breakpoint);
    if (*h < opt.min_step_s) {
      *stop = IntegrationStatus::kStepTooSmall;
      return false;
    }
    return true;
  }

  // Ends an accepted step of length h whose end state is y_new. dense(t) returns the state at
  // a time inside the step (called only with a uniform output grid, before y is overwritten).
  template <class DenseFn>
  StepEnd Accept(double h, const State& y_new, DenseFn&& dense) {
    double t_new = t_ + h;
    if (std::abs(t_new - breakpoint_) <= t_eps_) t_new = breakpoint_;
    if (std::abs(t_new - t1_) <= t_eps_) t_new = t1_;
    const bool at_breakpoint = t_new == breakpoint_;
    if (schedule_.interval_s > 0) {
      while (next_output_ < t_new - t_eps_ && next_output_ <= t1_ + t_eps_) {
        on_output_(next_output_, Side::kRight, dense(next_output_));
        AdvanceOutput();
      }
    }
    y_ = y_new;
    t_ = t_new;
    ++stats_.steps;
    const bool on_output_time = schedule_.interval_s > 0 && std::abs(t_ - next_output_) <= t_eps_;
    if (on_output_time || schedule_.every_step || t_ == t1_) on_output_(t_, Side::kLeft, y_);
    if (on_output_time) AdvanceOutput();
    sys_.AcceptStep(t_, y_);
    if (!detail::AllFinite(y_) || sys_.Diverged(y_)) return StepEnd::kDiverged;
    if (at_breakpoint && t_ < t1_) {
      sys_.Restart(t_, y_);
      breakpoint_ = sys_.NextBreakpoint(t_);
      return StepEnd::kRestarted;
    }
    return StepEnd::kContinue;
  }

  IntegrationStats Finish(IntegrationStatus status) {
    stats_.status = status;
    stats_.t_end_s = t_;
    return stats_;
  }

 private:
  void AdvanceOutput() {
    ++output_index_;
    next_output_ = t0_ + schedule_.interval_s * static_cast<double>(output_index_);
  }

  System& sys_;
  State& y_;
  double t0_, t1_, t_;
  OutputSchedule schedule_;
  OutputFn& on_output_;
  double t_eps_;  // time tolerance for landing on breakpoints and outputs
  double breakpoint_;
  double next_output_;
  long output_index_ = 1;
  IntegrationStats stats_;
};

}  // namespace pzt

#pragma once
// Integration of a system with breakpoints and memory, by one of the methods of
// IntegratorMethod (one class each, sharing StepSequence of integrator_base.hpp).
//
// A System provides:
//   using Scalar; static constexpr int kStates; using State = std::array<Scalar, kStates>;
//                                            // (SystemTypes<Scalar, kStates> declares them)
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
// methods also end steps at reversals: when a stage's input leaves the range spanned by the
// step's end points, the extremum is located on the cubic Hermite interpolant of the input and
// the step is shortened to end there.

#include "pzt/core/dormand_prince45.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/core/exponential_collocation.hpp"
#include "pzt/core/integrator_base.hpp"
#include "pzt/core/rosenbrock34.hpp"
#include "pzt/core/runge_kutta4.hpp"

namespace pzt {

namespace detail {
template <class System, class = void>
struct HasAffineSegments : std::false_type {};
template <class System>
struct HasAffineSegments<
    System, std::void_t<decltype(std::declval<const System&>().AffineBetweenBreakpoints())>>
    : std::true_type {};
}  // namespace detail

// Integrates sys from t0 to t1, starting from y (updated in place). on_output(t, side, y) is
// called before the memory of the step is folded, so it may evaluate the system at t.
template <class System, class OutputFn>
IntegrationStats Integrate(System& sys, typename System::State& y, double t0, double t1,
                           const IntegratorOptions& opt, const OutputSchedule& schedule,
                           OutputFn&& on_output) {
  StepSequence<System, std::remove_reference_t<OutputFn>> run(sys, y, t0, t1, schedule, on_output);
  IntegrationStats stats;
  switch (opt.method) {
    case IntegratorMethod::kRungeKutta4:
      stats = RungeKutta4::Integrate(run, opt);
      break;
    case IntegratorMethod::kRosenbrock34:
      stats = Rosenbrock34::Integrate(run, opt);
      break;
    case IntegratorMethod::kExponentialCollocation:
      if constexpr (detail::HasAffineSegments<System>::value) {
        if (schedule.interval_s == 0 && sys.AffineBetweenBreakpoints()) {
          stats = ExponentialCollocation::Integrate(run, opt);
          if (stats.status != IntegrationStatus::kStepTooSmall) break;
          // Its shortest step (2^-28 of a segment) could not meet the tolerance (seen at
          // tolerances of 1e-9 and below with large gains): Dormand-Prince, whose steps end
          // anywhere, takes over from there, and the stats name it.
        }
      }
      [[fallthrough]];
    case IntegratorMethod::kDormandPrince45:
      stats = DormandPrince45::Integrate(run, opt);
      stats.method = IntegratorMethod::kDormandPrince45;
      return stats;
  }
  stats.method = opt.method;
  return stats;
}

}  // namespace pzt

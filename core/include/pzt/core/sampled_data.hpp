#pragma once
// The continuous stage under a discrete controller: the controller samples x at t_k = k Ts,
// and its output is held (zero-order hold) until the next sample. Used to verify exported
// controllers against the continuous design, and to tune for a deployment target.
//
// Nothing is integrated. Over a sample the held voltage makes the hysteresis constant (it
// takes the voltage step exactly at the sample instant) and the plant linear, so [x, x'] is
// propagated exactly by a matrix exponential computed once for Ts. The indices of
// e = u_ref(t) - x / d_model are integrated in continuous time, so they compare with the
// continuous loop's: by Gauss-Legendre quadrature on the exact trajectory, on pieces of a
// sample short against the plant's fastest pole, split at the reference's breakpoints.

#include <functional>
#include <string>

#include "pzt/core/named_values.hpp"
#include "pzt/core/simulation.hpp"

namespace pzt {

// controller(t_k, u_ref(t_k), x(t_k)) -> u held over [t_k, t_k + Ts).
using SampledController = std::function<double(double t_s, double u_ref_V, double y_m)>;

// The stage's state when the first command arrives.
enum class SampledStart {
  // At rest at 0 V: the hysteresis path starts at u = 0, h = 0, and the first held voltage is
  // a step from 0 V (a stage switched on and left at 0 V; the physically usual start).
  kRestAtZero,
  // h = 0 at the first held voltage, the path starting there (the continuous loop's start, so
  // that the two compare like for like).
  kFirstCommand,
};
inline constexpr NamedValue<SampledStart> kSampledStartNames[] = {
    {SampledStart::kRestAtZero, "rest", "at rest at 0 V before the first command"},
    {SampledStart::kFirstCommand, "first-command",
     "h = 0 at the first command, as the continuous loop"}};
std::string SampledStartName(SampledStart start);
SampledStart ParseSampledStart(const std::string& name);

struct SampledDataResult {
  Indices indices;  // of e in volts over [0, t_end] (up to the stop of a diverged run)
  IntegrationStatus status = IntegrationStatus::kSuccess;  // kSuccess or kDiverged
  Trace trace;                                             // at every sample instant
};

// What a caller watches of a run sample by sample, in place of (or beside) its trace: called
// with what the trace records at every sample instant.
class SampledMonitor {
 public:
  virtual ~SampledMonitor() = default;
  virtual void Sample(const LoopSample<double>& sample) = 0;
};

// options: t_end_s and divergence_limit_m are used (the integrator options are not: nothing
// is integrated). with_trace false: the result's trace stays empty (the indices and status are
// the same), for callers that need the indices alone. monitor, if given, sees every sample.
SampledDataResult SimulateSampledData(const StageParams& plant, double model_d_m_per_V,
                                      SignalPtr reference, const SampledController& controller,
                                      double sample_time_s, const SimulationOptions& options,
                                      SampledStart start = SampledStart::kFirstCommand,
                                      bool with_trace = true, SampledMonitor* monitor = nullptr);

}  // namespace pzt

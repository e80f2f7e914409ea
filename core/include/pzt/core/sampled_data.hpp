#pragma once
// The continuous stage under a discrete controller: the controller samples x at t_k = k Ts,
// and its output is held (zero-order hold) until the next sample. Used to verify exported
// controllers against the continuous design.

#include <functional>

#include "pzt/core/hysteresis.hpp"
#include "pzt/core/simulation.hpp"

namespace pzt {

// The stage with a held input; the indices of e = u_ref(t) - x / d_model integrate in
// continuous time, so they compare with the continuous loop's.
class HeldInputStage {
 public:
  using Scalar = double;
  enum StateIndex { kX, kV, kIae, kIse, kItae, kItse, kCount };
  static constexpr int kStates = kCount;
  using State = std::array<double, kStates>;

  HeldInputStage(const StageParams& plant, double model_d_m_per_V, SignalPtr reference)
      : plant_(plant),
        hyst_(HysteresisCoefficients<double>::FromStage(plant)),
        inv_d_(1.0 / model_d_m_per_V),
        reference_(std::move(reference)) {}

  // Holds u from now on; the hysteresis takes the step exactly. The first call sets the start
  // of the path (h = 0 there), as the continuous loop's does.
  void Hold(double u_V) {
    if (started_) h_ = AdvanceHysteresis(hyst_, h_, u_V - u_);
    u_ = u_V;
    started_ = true;
  }

  double Derivatives(double t, Side side, const State& y, State& dy) const {
    dy[kX] = y[kV];
    dy[kV] = plant_.k_N_per_m / plant_.m_kg * (plant_.d_m_per_V * u_ - h_ - y[kX]) -
             plant_.b_Ns_per_m / plant_.m_kg * y[kV];
    const double e = reference_->Value(t, side) - y[kX] * inv_d_;
    dy[kIae] = std::abs(e);
    dy[kIse] = e * e;
    dy[kItae] = t * std::abs(e);
    dy[kItse] = t * e * e;
    return u_;
  }
  double MemoryInput(double, Side, const State&) const { return u_; }
  int ActiveStates() const { return kStates; }
  void AcceptStep(double, State&) {}
  void Restart(double, State&) {}
  double NextBreakpoint(double t) const { return reference_->NextBreakpoint(t); }
  double ErrorScale(int i) const { return i == kX ? 1e-6 : (i == kV ? 1e-3 : 1e-3); }
  bool Diverged(const State& y) const { return std::abs(y[kX]) > 1.0; }
  double h_m() const { return h_; }

 private:
  StageParams plant_;
  HysteresisCoefficients<double> hyst_;
  double inv_d_;
  SignalPtr reference_;
  double h_ = 0.0, u_ = 0.0;
  bool started_ = false;
};

// controller(t_k, u_ref(t_k), x(t_k)) -> u held over [t_k, t_k + Ts).
using SampledController = std::function<double(double t_s, double u_ref_V, double y_m)>;

struct SampledDataResult {
  Indices indices;  // of e in volts over [0, t_end]
  IntegrationStatus status = IntegrationStatus::kSuccess;
  Trace trace;  // at every sample instant
};

SampledDataResult SimulateSampledData(const StageParams& plant, double model_d_m_per_V,
                                      SignalPtr reference, const SampledController& controller,
                                      double sample_time_s, const SimulationOptions& options);

}  // namespace pzt

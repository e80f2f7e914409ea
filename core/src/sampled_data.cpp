#include "pzt/core/sampled_data.hpp"

#include <cmath>

#include "pzt/core/errors.hpp"

namespace pzt {

SampledDataResult SimulateSampledData(const StageParams& plant, double model_d_m_per_V,
                                      SignalPtr reference, const SampledController& controller,
                                      double ts, const SimulationOptions& options) {
  Validate(plant);
  options.Validate();
  if (!(ts > 0 && std::isfinite(ts))) ThrowViolation("sample time", ts, "finite and > 0");
  HeldInputStage stage(plant, model_d_m_per_V, reference);
  HeldInputStage::State y{};
  SampledDataResult out;
  const long samples = static_cast<long>(std::ceil(options.t_end_s / ts - 1e-9));
  for (long k = 0; k < samples; ++k) {
    const double t0 = k * ts, t1 = std::min(options.t_end_s, (k + 1) * ts);
    const double u_ref = reference->Value(t0, Side::kRight);
    const double u = controller(t0, u_ref, y[HeldInputStage::kX]);
    stage.Hold(u);
    out.trace.Append({t0, u_ref, u, y[HeldInputStage::kX], stage.h_m(), 0.0,
                      u_ref - y[HeldInputStage::kX] / model_d_m_per_V});
    const IntegrationStats stats =
        Integrate(stage, y, t0, t1, options.integrator, {}, [](double, Side, const auto&) {});
    if (stats.status != IntegrationStatus::kSuccess) {
      out.status = stats.status;
      break;
    }
  }
  out.indices = {y[HeldInputStage::kIae], y[HeldInputStage::kIse], y[HeldInputStage::kItae],
                 y[HeldInputStage::kItse]};
  return out;
}

}  // namespace pzt

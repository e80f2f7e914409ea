#pragma once
// Classical Runge-Kutta 4 with a fixed step, shortened to land on breakpoints and outputs: the
// method of convergence studies and of the identification fits (one step per log sample).

#include "pzt/core/integrator_base.hpp"

namespace pzt {

struct RungeKutta4 {
  template <class Run>
  static IntegrationStats Integrate(Run& run, const IntegratorOptions& opt) {
    auto& sys = run.system();
    const auto& y = run.state();
    const int n = sys.ActiveStates();
    IntegrationStats& stats = run.stats();
    typename Run::State k1, k2, k3, k4, ytmp = y, ynew = y;
    while (!run.Done()) {
      if (stats.steps >= opt.max_steps) return run.Finish(IntegrationStatus::kStepLimit);
      bool at_breakpoint;
      const double h = run.Clip(opt.fixed_step_s, /*stop_at_outputs=*/true, &at_breakpoint);
      const double t = run.t(), t_mid = t + 0.5 * h;
      sys.Derivatives(t, Side::kRight, y, k1);
      for (int i = 0; i < n; ++i) ytmp[i] = y[i] + (0.5 * h) * k1[i];
      sys.Derivatives(t_mid, Side::kRight, ytmp, k2);
      for (int i = 0; i < n; ++i) ytmp[i] = y[i] + (0.5 * h) * k2[i];
      sys.Derivatives(t_mid, Side::kRight, ytmp, k3);
      for (int i = 0; i < n; ++i) ytmp[i] = y[i] + h * k3[i];
      sys.Derivatives(t + h, Side::kLeft, ytmp, k4);
      for (int i = 0; i < n; ++i)
        ynew[i] = y[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
      stats.derivative_evaluations += 4;
      const auto end = run.Accept(h, ynew, [&](double) { return ynew; });
      if (end == Run::StepEnd::kDiverged) return run.Finish(IntegrationStatus::kDiverged);
    }
    return run.Finish(IntegrationStatus::kSuccess);
  }
};

}  // namespace pzt

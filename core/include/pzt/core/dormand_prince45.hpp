#pragma once
// Dormand-Prince 5(4) with FSAL, PI step-size control and dense output (Hairer, Norsett &
// Wanner, Solving ODEs I, 2nd ed., section II.5 and code DOPRI5). Explicit: on a closed stage
// loop its steps are limited by stability against the loop's fast poles, not by accuracy.

#include "pzt/core/integrator_base.hpp"

namespace pzt {

struct DormandPrince45 {
  template <class Run>
  static IntegrationStats Integrate(Run& run, const IntegratorOptions& opt) {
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
    constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920,
                     e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;
    constexpr double d1 = -12715105075.0 / 11282082432, d3 = 87487479700.0 / 32700410799,
                     d4 = -10690763975.0 / 1880347072, d5 = 701980252875.0 / 199316789632,
                     d6 = -1453857185.0 / 822651844, d7 = 69997945.0 / 29380423;
    using State = typename Run::State;
    auto& sys = run.system();
    const State& y = run.state();
    const int n = sys.ActiveStates();
    IntegrationStats& stats = run.stats();
    State k1, k2, k3, k4, k5, k6, k7, ytmp = y, ynew = y, err = y;
    State r1, r2, r3, r4, r5, ydense = y;
    std::array<double, Run::SystemType::kStates> atol{};
    for (int i = 0; i < n; ++i) atol[i] = opt.absolute_tolerance * sys.ErrorScale(i);

    std::array<double, 7> stage_input;  // memory input at the stages, in time order
    stage_input[0] = sys.Derivatives(run.t(), Side::kRight, y, k1);
    stats.derivative_evaluations += 1;
    double h = detail::InitialStep(sys, y, k1, run.span_s(), opt);
    double fac_old = 1e-4;
    bool last_rejected = false;
    bool shortened_at_reversal = false;
    auto input_rate_at_start = [&] {
      const double eps = 1e-4 * std::max(h, 1e-12);
      return detail::MemoryInputRate(sys, run.t(), y, k1, stage_input[0], eps, ytmp);
    };
    double input_rate_start = input_rate_at_start();

    while (!run.Done()) {
      bool hits_breakpoint;
      IntegrationStatus stop;
      if (!run.BeginStep(opt, &h, &hits_breakpoint, &stop)) return run.Finish(stop);
      const double t = run.t();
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
      if (err_norm > 1.0) {
        shortened_at_reversal = false;
        h /= std::min(5.0, fac11 / 0.9);
        last_rejected = true;
        ++stats.rejected_steps;
        continue;
      }
      const double input_rate_end =
          detail::MemoryInputRate(sys, t + h, ynew, k7, stage_input[6], -1e-4 * h, ytmp);
      if (!shortened_at_reversal && input_rate_start * input_rate_end < 0) {
        const double th = detail::ReversalFraction(stage_input[0], stage_input[6], input_rate_start,
                                                   input_rate_end, h);
        if (th > 1e-3 && th < 1.0 - 1e-3) {
          h *= th;
          shortened_at_reversal = true;
          ++stats.reversals;
          continue;
        }
      }
      double fac = fac11 / std::pow(fac_old, opt.pi_beta);
      fac = std::clamp(fac / 0.9, 0.2, 10.0);
      double h_new = h / fac;
      fac_old = std::max(err_norm, 1e-4);
      if (last_rejected) h_new = std::min(h_new, h);
      last_rejected = false;
      bool have_dense = false;
      auto dense = [&](double t_out) {
        if (!have_dense) {
          for (int i = 0; i < n; ++i) {
            r1[i] = y[i];
            r2[i] = ynew[i] - y[i];
            r3[i] = h * k1[i] - r2[i];
            r4[i] = r2[i] - h * k7[i] - r3[i];
            r5[i] =
                h * (d1 * k1[i] + d3 * k3[i] + d4 * k4[i] + d5 * k5[i] + d6 * k6[i] + d7 * k7[i]);
          }
          have_dense = true;
        }
        const double th = (t_out - t) / h, th1 = 1.0 - th;
        for (int i = 0; i < n; ++i)
          ydense[i] = r1[i] + th * (r2[i] + th1 * (r3[i] + th * (r4[i] + th1 * r5[i])));
        return ydense;
      };
      const auto end = run.Accept(h, ynew, dense);
      if (end == Run::StepEnd::kDiverged) return run.Finish(IntegrationStatus::kDiverged);
      k1 = k7;
      stage_input[0] = stage_input[6];
      // After a step that ended at an extremum the rate is ~0 and its sign meaningless.
      input_rate_start = shortened_at_reversal ? 0.0 : input_rate_end;
      if (end == Run::StepEnd::kRestarted) {
        stage_input[0] = sys.Derivatives(run.t(), Side::kRight, y, k1);  // inputs may jump
        ++stats.derivative_evaluations;
        input_rate_start = input_rate_at_start();
      }
      h = h_new;
      shortened_at_reversal = false;
    }
    return run.Finish(IntegrationStatus::kSuccess);
  }
};

}  // namespace pzt

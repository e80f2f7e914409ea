#pragma once
// The model's prediction of a log: the stage (StageOpenLoop, the kernel simulate runs) driven
// by the logged voltage, read at the log's sample times, plus the per-log nuisance terms.
// Templated so that the same code gives residuals (double) and Jacobians (ceres::Jet).

#include <algorithm>
#include <cmath>
#include <vector>

#include "pzt/core/integrator.hpp"
#include "pzt/core/signals.hpp"
#include "pzt/core/stage_open_loop.hpp"

namespace pzt::identify {

struct ModelOptions {
  // Runge-Kutta 4 step: at most the median sample interval and at most
  // stability_fraction / |fastest mechanical pole| (RK4 is stable up to |h lambda| = 2.78;
  // 0.5 keeps the local error below ~3e-4 of the fast mode).
  double stability_fraction = 0.5;
  // A parameter set whose mechanics need more steps per sample interval than this is refused
  // (the cost functor returns false, Ceres shrinks its step): such poles are far beyond what
  // the sample rate resolves.
  int max_substeps = 8;
  double divergence_limit_m = 1.0;  // |x| beyond this is a diverged run
  void Validate() const;
};

// |fastest root| of m s^2 + b s + k [rad/s].
inline double FastestPole_rad_per_s(double m, double b, double k) {
  const double disc = b * b - 4 * m * k;
  return disc > 0 ? (b + std::sqrt(disc)) / (2 * m) : std::sqrt(k / m);
}

// Calls on_sample(i, x, x') at every sample i of `input`. False when the run diverges or needs
// more than max_substeps steps per sample interval.
template <typename T, class OnSample>
bool SimulateLog(const StageParameters<T>& plant, const SampledSignal& input, const T& h0_m,
                 const ModelOptions& options, OnSample&& on_sample) {
  const std::vector<double>& t = input.times();
  const size_t n = t.size();
  const double dt = (t.back() - t.front()) / double(n - 1);
  const double pole = FastestPole_rad_per_s(ScalarValue(plant.m_kg), ScalarValue(plant.b_Ns_per_m),
                                            ScalarValue(plant.k_N_per_m));
  if (!std::isfinite(pole) || !(pole > 0)) return false;
  const double substeps = std::ceil(dt * pole / options.stability_fraction);
  if (!(substeps <= options.max_substeps)) return false;
  IntegratorOptions integrator;
  integrator.method = IntegratorMethod::kRungeKutta4;
  // Slightly above dt / substeps so that rounding never leaves a sliver step before a sample.
  integrator.fixed_step_s = dt / std::max(1.0, substeps) * (1.0 + 1e-9);
  integrator.max_steps = static_cast<long>(n) * (options.max_substeps + 2) + 16;
  OutputSchedule schedule;
  schedule.every_step = true;

  StageOpenLoop<T> system(plant, input, h0_m, options.divergence_limit_m);
  auto y = system.Initialize();
  size_t next = 0;
  const double t_eps = 1e-9 * dt;
  const IntegrationStats stats =
      Integrate(system, y, t.front(), t.back(), integrator, schedule,
                [&](double time, Side, const typename StageOpenLoop<T>::State& state) {
                  if (next < n && time >= t[next] - t_eps) on_sample(next++, state[0], state[1]);
                });
  return stats.status == IntegrationStatus::kSuccess && next == n;
}

// x at time `time` from the samples of SimulateLog by cubic Hermite interpolation (values and
// slopes), so that a delay is a smooth parameter; held at the first sample before the log.
template <typename T, typename Time>
T InterpolateOutput(const std::vector<double>& t, const std::vector<T>& x, const std::vector<T>& v,
                    const Time& time) {
  const double tv = ScalarValue(time);
  if (tv <= t.front()) return x.front();
  if (tv >= t.back()) return x.back();
  const size_t i = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), tv) - t.begin()) - 1;
  const double h = t[i + 1] - t[i];
  const Time s = (time - t[i]) / h;
  const Time s2 = s * s, s3 = s2 * s;
  return (2.0 * s3 - 3.0 * s2 + 1.0) * x[i] + (s3 - 2.0 * s2 + s) * h * v[i] +
         (-2.0 * s3 + 3.0 * s2) * x[i + 1] + (s3 - s2) * h * v[i + 1];
}

// Calls out(i, prediction) with the output predicted at every sample, x(t_i - delay) + offset.
// nuisance = {offset, h0, delay}; with_delay interpolates even at delay = 0, so that a free
// delay gets its derivative.
template <typename T, class Out>
bool PredictLog(const StageParameters<T>& plant, const SampledSignal& input, const T* nuisance,
                bool with_delay, const ModelOptions& options, Out&& out) {
  bool finite = true;
  auto emit = [&](size_t i, const T& x) {
    const T prediction = x + nuisance[0];
    finite = finite && IsFiniteScalar(prediction);
    out(i, prediction);
  };
  if (!with_delay && ScalarValue(nuisance[2]) == 0.0) {
    const bool ok = SimulateLog(plant, input, nuisance[1], options,
                                [&](size_t i, const T& x, const T&) { emit(i, x); });
    return ok && finite;
  }
  // Reused between calls: a fresh 10k-sample Jet buffer per evaluation costs page faults.
  thread_local std::vector<T> x, v;
  const std::vector<double>& t = input.times();
  x.resize(t.size());
  v.resize(t.size());
  const bool ok =
      SimulateLog(plant, input, nuisance[1], options, [&](size_t i, const T& xi, const T& vi) {
        x[i] = xi;
        v[i] = vi;
      });
  if (!ok) return false;
  for (size_t i = 0; i < t.size(); ++i) emit(i, InterpolateOutput(t, x, v, T(t[i] - nuisance[2])));
  return finite;
}

}  // namespace pzt::identify

#pragma once
// The piezo stage as an identify model (model.hpp), tag "piezo-stage": the kernel's stage
// (docs/model.md, m x'' + b x' + k x = k (d u - h) with Bouc-Wen h) driven by the logged
// voltage through PiezoStageSystem, read at the sample times.
//
// Parameters m, b, k, d, alpha, beta, gamma, n; all positive but gamma (beta + gamma > 0 is what
// makes h saturate). From voltage and displacement only m/k and b/k are identifiable, so k is
// fixed by default; n is fixed at 1 (the exact hysteresis update) unless freed (--free n: the
// generalized update with n differentiable, bounded to [1, 4]). Initial states x0, v0, h0.

#include <algorithm>
#include <cmath>
#include <limits>

#include "pzt/core/integrator.hpp"
#include "pzt/core/stage.hpp"
#include "pzt/identify/model.hpp"
#include "pzt/models/piezo_stage_system.hpp"

namespace pzt::identify {

class PiezoStage : public Model {
 public:
  static constexpr int kParameters = 8;  // m, b, k, d, alpha, beta, gamma, n
  static constexpr int kStates = 3;      // x0, v0, h0
  enum Index { kM, kB, kK, kD, kAlpha, kBeta, kGamma, kN };

  const std::string& Tag() const override;
  const std::string& Summary() const override;
  const std::string& InputUnit() const override;
  const std::vector<ParameterInfo>& Parameters() const override;
  const std::vector<ParameterInfo>& InitialStates() const override;
  const std::vector<Combination>& Identifiable() const override;
  std::string CheckFreeSet(const std::vector<bool>& free,
                           const std::vector<double>& values) const override;
  std::vector<std::vector<std::string>> StartGroups() const override {
    return {{"m", "b", "k"}, {"d", "alpha", "beta", "gamma", "n"}};
  }
  std::vector<double> DefaultStart(const std::vector<StageLog>& logs,
                                   const std::vector<bool>& given, std::vector<double> values,
                                   InitialStateKind initial,
                                   const ModelOptions& options) const override;
  double FastestPole_rad_per_s(const std::vector<double>& values) const override;
  nlohmann::json ParametersJson(const std::vector<double>& values) const override;
  ModelExample Example() const override;
  std::vector<std::string> PlausibilityWarnings(const std::vector<double>& values,
                                                const std::vector<StageLog>& logs) const override;
  std::vector<std::string> Warnings(const std::vector<double>& values,
                                    const std::vector<bool>& free,
                                    double sample_interval_s) const override;

  template <typename T>
  static StageParameters<T> Stage(const T* p) {
    StageParameters<T> s;
    s.m_kg = p[kM];
    s.b_Ns_per_m = p[kB];
    s.k_N_per_m = p[kK];
    s.d_m_per_V = p[kD];
    s.alpha = p[kAlpha];
    s.beta_per_V = p[kBeta];
    s.gamma_per_V = p[kGamma];
    s.n = ScalarValue(p[kN]);
    return s;
  }
  static std::vector<double> Values(const StageParams& stage);

  // |fastest root| of m s^2 + b s + k [rad/s]; NaN (a candidate the fit refuses) unless m > 0.
  static double Pole(double m, double b, double k) {
    if (!(m > 0)) return std::numeric_limits<double>::quiet_NaN();
    const double disc = b * b - 4 * m * k;
    return disc > 0 ? (b + std::sqrt(disc)) / (2 * m) : std::sqrt(k / m);
  }

  template <typename T, class OnSample>
  static bool Simulate(const T* p, const SimulationInput& in, const T* state0,
                       OnSample&& on_sample) {
    const StageParameters<T> plant = Stage(p);
    const ModelOptions& options = *in.options;
    const std::vector<double>& t = in.input->times();
    const size_t n = t.size();
    const double dt = (t.back() - t.front()) / double(n - 1);
    const double pole =
        Pole(ScalarValue(plant.m_kg), ScalarValue(plant.b_Ns_per_m), ScalarValue(plant.k_N_per_m));
    if (!std::isfinite(pole) || !(pole > 0)) return false;
    const double substeps = std::max(1.0, std::ceil(dt * pole / options.stability_fraction));
    if (!(substeps <= options.max_substeps)) return false;
    IntegratorOptions integrator;
    integrator.method = IntegratorMethod::kRungeKutta4;
    // Slightly above dt / substeps so that rounding never leaves a sliver step before a sample.
    integrator.fixed_step_s = dt / substeps * (1.0 + 1e-9);
    integrator.max_steps = static_cast<long>(n) * (static_cast<long>(substeps) + 2) + 16;
    OutputSchedule schedule;
    schedule.every_step = true;

    const bool given_h0 = in.initial != InitialStateKind::kZeroHistory;
    const bool n_free = options.free_parameters.size() > kN && options.free_parameters[kN];
    PiezoStageSystem<T> system(plant, *in.input, given_h0 ? state0[2] : T(0.0),
                               options.divergence_limit_m, options.input_hold, p[kN], n_free);
    auto y = in.initial == InitialStateKind::kRest ? system.Initialize()
             : in.initial == InitialStateKind::kZeroHistory
                 ? system.InitializeFromZeroHistory()
                 : system.InitializeAt(state0[0], state0[1]);
    size_t next = 0;
    const double t_eps = 1e-9 * dt;
    const IntegrationStats stats =
        Integrate(system, y, t.front(), t.back(), integrator, schedule,
                  [&](double time, Side, const typename PiezoStageSystem<T>::State& state) {
                    if (next < n && time >= t[next] - t_eps) on_sample(next++, state[0], state[1]);
                  });
    return stats.status == IntegrationStatus::kSuccess && next == n;
  }
};

ModelPtr MakePiezoStageModel();

}  // namespace pzt::identify

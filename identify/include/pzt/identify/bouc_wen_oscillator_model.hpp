#pragma once
// The classical Bouc-Wen oscillator as an identify model (model.hpp), tag
// "bouc-wen-oscillator": m y'' + c y' + k y + z = u with Bouc-Wen z driven by y
// (core/bouc_wen_oscillator.hpp, docs/boucwen.md), u the logged force [N], y the displacement.
//
// Parameters m, c, k, alpha, beta_gamma, beta_delta: beta, gamma and delta enter only as the
// products beta gamma and beta delta, so those are fitted; nu is fixed at 1 (the exact update).
// With the force logged every parameter is identifiable. The force is reconstructed as a
// band-limited signal between its samples (band_limited_input.hpp), so logs must be uniformly
// sampled. Initial states y0, v0, z0: zero-history is the benchmark's start (at rest, z = 0).

#include <cmath>
#include <vector>

#include "pzt/core/band_limited_input.hpp"
#include "pzt/core/bouc_wen_oscillator.hpp"
#include "pzt/core/integrator.hpp"
#include "pzt/identify/model.hpp"

namespace pzt::identify {

class BoucWenOscillatorModel : public Model {
 public:
  static constexpr int kParameters = 6;  // m, c, k, alpha, beta_gamma, beta_delta
  static constexpr int kStates = 3;      // y0, v0, z0
  enum Index { kM, kC, kK, kAlpha, kBetaGamma, kBetaDelta };

  const std::string& Tag() const override;
  const std::string& Summary() const override;
  const std::vector<ParameterInfo>& Parameters() const override;
  const std::vector<ParameterInfo>& InitialStates() const override;
  const std::vector<Combination>& Identifiable() const override;
  std::string CheckFreeSet(const std::vector<bool>& free,
                           const std::vector<double>& values) const override;
  std::vector<double> DefaultStart(const std::vector<StageLog>& logs,
                                   const std::vector<bool>& given, std::vector<double> values,
                                   InitialStateKind initial,
                                   const ModelOptions& options) const override;
  double FastestPole_rad_per_s(const std::vector<double>& values) const override;
  nlohmann::json ParametersJson(const std::vector<double>& values) const override;

  template <typename T>
  static OscillatorParameters<T> Oscillator(const T* p) {
    return {p[kM], p[kC], p[kK], p[kAlpha], p[kBetaGamma], p[kBetaDelta], 1.0};
  }

  // The logged input as a band-limited signal, built once per log and thread (the windowed-sinc
  // pass costs about as much as one simulation). Throws InvalidArgument for a non-uniform log.
  static const BandLimitedInput& BandLimited(const SampledSignal& input);

  // Dormand-Prince at 1e-8 (against 1 mm and 0.3 m/s), the steps ending at the reversals of
  // y'. Looser tolerances are accurate enough (3e-9 m at 1e-6) but make the cost jump by ~1e-6
  // of itself between nearby parameters as the step pattern changes, which keeps
  // Levenberg-Marquardt taking noise steps (28 iterations instead of 9 on the benchmark).
  static IntegratorOptions Integrator(size_t samples);

  template <typename T, class OnSample>
  static bool Simulate(const T* p, const SimulationInput& in, const T* state0,
                       OnSample&& on_sample) {
    const BandLimitedInput& input = BandLimited(*in.input);
    const OscillatorParameters<T> params = Oscillator(p);
    if (!(ScalarValue(params.m_kg) > 0) || !(ScalarValue(params.k_N_per_m) > 0)) return false;
    BoucWenOscillator<T> system(params, input, in.options->divergence_limit_m);
    T y0(0.0), v0(0.0), z0(0.0);  // zero-history: the benchmark's start
    if (in.initial == InitialStateKind::kRest) {
      // At rest in equilibrium with the first sample: k y0 + z0 = u(t0), z0 free.
      z0 = state0[2];
      y0 = (T(input.sample_values().front()) - z0) / params.k_N_per_m;
    } else if (in.initial == InitialStateKind::kEstimate) {
      y0 = state0[0];
      v0 = state0[1];
      z0 = state0[2];
    }
    auto state = system.Initialize(y0, v0, z0);
    const size_t n = input.samples();
    OutputSchedule schedule;
    schedule.interval_s = input.interval_s();
    size_t next = 0;
    const IntegrationStats stats = Integrate(
        system, state, input.t0_s(), input.t0_s() + input.interval_s() * double(n - 1),
        Integrator(n), schedule, [&](double, Side, const typename BoucWenOscillator<T>::State& s) {
          if (next < n) on_sample(next++, s[0], s[1]);
        });
    return stats.status == IntegrationStatus::kSuccess && next == n;
  }
};

ModelPtr MakeBoucWenOscillatorModel();

}  // namespace pzt::identify

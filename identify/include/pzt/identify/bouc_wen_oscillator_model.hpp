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

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "pzt/core/integrator.hpp"
#include "pzt/identify/model.hpp"
#include "pzt/models/band_limited_input.hpp"
#include "pzt/models/bouc_wen_oscillator.hpp"

namespace pzt::identify {

class BoucWenOscillatorModel : public Model {
 public:
  static constexpr int kParameters = 6;  // m, c, k, alpha, beta_gamma, beta_delta
  static constexpr int kStates = 3;      // y0, v0, z0
  // Runge-Kutta 4 steps per sample interval (IntegrateOscillatorFixedStep, fourth order with its
  // steps ending at the reversals of y'): 3.7e-9 m RMS from a 1e-12 Dormand-Prince solution on
  // the benchmark's multisine, 5.5e-8 m at 2 steps. Fixed steps make the cost a smooth function
  // of the parameters (and Jets take the same steps as values). The adaptive method's steps
  // change between nearby parameters, so its cost jumps by ~1e-6 of itself at tolerance 1e-6,
  // and Levenberg-Marquardt took 10-38 iterations instead of 8 on the benchmark.
  static constexpr int kSubsteps = 4;
  enum Index { kM, kC, kK, kAlpha, kBetaGamma, kBetaDelta };

  const std::string& Tag() const override;
  const std::string& Summary() const override;
  const std::string& InputUnit() const override;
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
  ModelExample Example() const override;
  std::vector<std::string> PlausibilityWarnings(const std::vector<double>& values,
                                                const std::vector<StageLog>& logs) const override;

  template <typename T>
  static OscillatorParameters<T> Oscillator(const T* p) {
    return {p[kM], p[kC], p[kK], p[kAlpha], p[kBetaGamma], p[kBetaDelta], 1.0};
  }

  // The logged input as a band-limited signal, built once per log and thread (the windowed-sinc
  // pass costs about as much as one simulation). Throws InvalidArgument for a non-uniform log.
  static const BandLimitedInput& BandLimited(const SampledSignal& input);

  // Fastest pole [rad/s]: the small-motion stiffness k + alpha (z ~ alpha y), plus the damping's
  // real part. NaN (a candidate the fit refuses) unless m > 0.
  static double Pole(double m, double c, double k, double alpha) {
    if (!(m > 0)) return std::numeric_limits<double>::quiet_NaN();
    return std::sqrt(std::max(0.0, k + alpha) / m) + std::abs(c) / (2 * m);
  }

  // Runge-Kutta 4 steps per sample interval: kSubsteps, more when the fastest pole needs them
  // (|h lambda| <= options.stability_fraction), 0 beyond options.max_substeps (a refused run).
  static int Substeps(double sample_interval_s, double fastest_pole_rad_per_s,
                      const ModelOptions& options);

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
    const double pole = Pole(ScalarValue(params.m_kg), ScalarValue(params.c_Ns_per_m),
                             ScalarValue(params.k_N_per_m), ScalarValue(params.alpha_N_per_m));
    const int substeps = Substeps(input.interval_s(), pole, *in.options);
    if (substeps == 0) return false;
    const size_t n = input.samples();
    const IntegrationStats stats = IntegrateOscillatorFixedStep(
        system, state, input.t0_s(), input.interval_s(), n, substeps,
        [&](size_t i, const typename BoucWenOscillator<T>::State& s) { on_sample(i, s[0], s[1]); });
    return stats.status == IntegrationStatus::kSuccess;
  }
};

ModelPtr MakeBoucWenOscillatorModel();

}  // namespace pzt::identify

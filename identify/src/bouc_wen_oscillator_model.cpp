#include "pzt/identify/bouc_wen_oscillator_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include "pzt/core/errors.hpp"
#include "pzt/identify/model_cost.hpp"
#include "pzt/identify/plausibility.hpp"

namespace pzt::identify {

namespace {

using Model_ = BoucWenOscillatorModel;
constexpr double kPi = 3.14159265358979323846;

// Response of y'' + 2 zeta w0 y' + w0^2 y = u (unit mass) from rest, with u linear between
// samples: the exact discretisation of the state [y, y'] augmented with u and its slope.
void LinearResponse(const std::vector<double>& u, double dt, double w0, double zeta,
                    std::vector<double>* y) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M(0, 1) = 1.0;
  M(1, 0) = -w0 * w0;
  M(1, 1) = -2 * zeta * w0;
  M(1, 2) = 1.0;
  M(2, 3) = 1.0;
  const Eigen::Matrix4d E = (M * dt).exp();
  y->resize(u.size());
  double x0 = 0.0, x1 = 0.0;
  for (size_t i = 0; i < u.size(); ++i) {
    (*y)[i] = x0;
    const double slope = i + 1 < u.size() ? (u[i + 1] - u[i]) / dt : 0.0;
    const double n0 = E(0, 0) * x0 + E(0, 1) * x1 + E(0, 2) * u[i] + E(0, 3) * slope;
    const double n1 = E(1, 0) * x0 + E(1, 1) * x1 + E(1, 2) * u[i] + E(1, 3) * slope;
    x0 = n0;
    x1 = n1;
  }
}

struct LinearFit {
  double w0 = 0.0, zeta = 0.0, gain = 0.0;  // gain = 1 / m
  double sse = std::numeric_limits<double>::infinity();
};

// The gain and an offset by least squares for one (w0, zeta); keeps the best.
void ScoreLinear(const std::vector<double>& u, const std::vector<double>& y, double dt, double w0,
                 double zeta, LinearFit* best) {
  std::vector<double> r;
  LinearResponse(u, dt, w0, zeta, &r);
  const double n = double(y.size());
  double sr = 0, sy = 0, srr = 0, sry = 0, syy = 0;
  for (size_t i = 0; i < y.size(); ++i) {
    sr += r[i];
    sy += y[i];
    srr += r[i] * r[i];
    sry += r[i] * y[i];
    syy += y[i] * y[i];
  }
  const double var_r = srr - sr * sr / n, cov = sry - sr * sy / n, var_y = syy - sy * sy / n;
  if (!(var_r > 0)) return;
  const double g = cov / var_r;
  if (!(g > 0)) return;
  const double sse = var_y - g * cov;
  if (sse < best->sse) *best = {w0, zeta, g, sse};
}

}  // namespace

const std::string& Model_::Tag() const {
  static const std::string tag = kOscillatorModelTag;
  return tag;
}

const std::string& Model_::Summary() const {
  static const std::string summary =
      "Bouc-Wen oscillator: m y'' + c y' + k y + z = u, z' = alpha y' - beta gamma |y'| z - "
      "beta delta y' |z| (u force [N], y [m]; docs/boucwen.md)";
  return summary;
}

const std::string& Model_::InputUnit() const {
  static const std::string unit = "N";
  return unit;
}

const std::vector<ParameterInfo>& Model_::Parameters() const {
  // All free by default (the force is logged, so every parameter is identifiable); the values
  // are placeholders for a parameter fixed without a value, the start comes from the logs.
  static const std::vector<ParameterInfo> params = {
      {"m", "kg", true, 1.0, true, 1.0, 2.0},       {"c", "N s/m", true, 1.0, true, 1.0, 2.0},
      {"k", "N/m", true, 1.0, true, 1.0},           {"alpha", "N/m", true, 1.0, true, 1.0},
      {"beta_gamma", "1/m", false, 1e3, true, 0.0}, {"beta_delta", "1/m", false, 1e3, true, 0.0},
  };
  return params;
}

const std::vector<ParameterInfo>& Model_::InitialStates() const {
  // Under rest only z0 is free: y0 = (u(t0) - z0) / k and v0 = 0 follow from it.
  static const std::vector<ParameterInfo> states = {
      {"y0", "m", false, 1e-4, false, 0.0},
      {"v0", "m/s", false, 1e-2, false, 0.0},
      {"z0", "N", false, 1.0, true, 0.0},
  };
  return states;
}

const std::vector<Combination>& Model_::Identifiable() const {
  static const std::vector<Combination> none;  // with the force logged, every parameter
  return none;
}

std::string Model_::CheckFreeSet(const std::vector<bool>&, const std::vector<double>&) const {
  return "beta, gamma and delta enter the model only as the products beta_gamma = beta*gamma "
         "and beta_delta = beta*delta, which are what is fitted; nu is fixed at 1.";
}

double Model_::FastestPole_rad_per_s(const std::vector<double>& v) const {
  return Pole(v[kM], v[kC], v[kK], v[kAlpha]);
}

nlohmann::json Model_::ParametersJson(const std::vector<double>& v) const {
  return OscillatorToJson(Oscillator(v.data()));
}

std::vector<std::string> Model_::PlausibilityWarnings(const std::vector<double>& values,
                                                      const std::vector<StageLog>& logs) const {
  (void)values;
  return ImplausibleOscillatorUnitWarnings(logs);
}

ModelExample Model_::Example() const {
  const OscillatorParams truth;  // the benchmark's
  ModelExample example;
  example.values = {truth.m_kg,          truth.c_Ns_per_m,       truth.k_N_per_m,
                    truth.alpha_N_per_m, truth.beta_gamma_per_m, truth.beta_delta_per_m};
  example.refused = example.values;
  example.refused[kM] = 1e-6;  // a pole of 3e5 rad/s: 1,000 RK4 steps per sample, beyond 64
  // The benchmark's excitation: 5-150 Hz at 50 N RMS, 750 Hz, one period of 8192 samples.
  SetExampleMultisine(750.0, 8192, 0.0, 50.0, 5.0, 150.0, &example);
  example.noise_m = 8e-6;
  example.initial = InitialStateKind::kZeroHistory;
  // The Jets do not see the integrator's cuts at reversals move with the parameters (0.3 % on
  // the benchmark's multisine, IntegrateOscillatorFixedStep).
  example.jacobian_tolerance = 1e-2;
  return example;
}

const BandLimitedInput& Model_::BandLimited(const SampledSignal& signal) {
  thread_local std::vector<double> times, values;
  thread_local std::unique_ptr<BandLimitedInput> cached;
  if (!cached || signal.times() != times || signal.values() != values) {
    const std::vector<double>& t = signal.times();
    if (BandLimitedInput::FirstNonUniformSample(t) < t.size())
      throw InvalidArgument(
          "bouc-wen-oscillator: the log is not uniformly sampled; the force is reconstructed as "
          "a band-limited signal between samples, which needs a constant rate");
    times = t;
    values = signal.values();
    cached = std::make_unique<BandLimitedInput>(
        t.front(), (t.back() - t.front()) / double(t.size() - 1), values);
  }
  return *cached;
}

int Model_::Substeps(double dt, double pole, const ModelOptions& options) {
  if (!std::isfinite(pole) || !(pole > 0)) return 0;
  const double needed = std::ceil(dt * pole / options.stability_fraction);
  if (!(needed <= options.max_substeps)) return 0;
  return std::max(kSubsteps, static_cast<int>(needed));
}

std::vector<double> Model_::DefaultStart(const std::vector<StageLog>& logs,
                                         const std::vector<bool>& given, std::vector<double> values,
                                         InitialStateKind, const ModelOptions&) const {
  if (logs.empty()) throw InvalidArgument("DefaultStart: no logs");
  if (std::all_of(given.begin(), given.end(), [](bool g) { return g; })) return values;
  // The linear oscillator (beta gamma = beta delta = 0, so z = alpha y and the stiffness is
  // k + alpha) by variable projection: for each natural frequency and damping ratio the
  // response is linear in 1 / m. A grid over w0 from fs/1000 to fs/4 and zeta 0.3 % to 30 %,
  // then a finer one around the best.
  const StageLog& log = logs.front();
  const double dt = log.MedianInterval_s();
  LinearFit best;
  const double w_lo = 2 * kPi / (1000 * dt), w_hi = 2 * kPi / (4 * dt);
  constexpr int kFrequencies = 40, kDampings = 6;
  const double w_ratio = std::pow(w_hi / w_lo, 1.0 / (kFrequencies - 1));
  const double z_ratio = std::pow(100.0, 1.0 / (kDampings - 1));
  for (int i = 0; i < kFrequencies; ++i)
    for (int j = 0; j < kDampings; ++j)
      ScoreLinear(log.u_V, log.y_m, dt, w_lo * std::pow(w_ratio, i), 0.003 * std::pow(z_ratio, j),
                  &best);
  if (!std::isfinite(best.sse))
    throw InvalidArgument("bouc-wen-oscillator: no linear oscillator explains " + log.file +
                          " (is the output a displacement driven by the input force?)");
  const LinearFit coarse = best;
  for (int i = -4; i <= 4; ++i)
    for (int j = -4; j <= 4; ++j)
      ScoreLinear(log.u_V, log.y_m, dt, coarse.w0 * std::pow(w_ratio, i / 4.0),
                  coarse.zeta * std::pow(z_ratio, j / 4.0), &best);
  const double m = 1.0 / best.gain;
  const double stiffness = m * best.w0 * best.w0;
  // Half the stiffness in each spring, no hysteresis yet: the fit finds the split and the loop.
  const double start[kParameters] = {
      m, 2 * best.zeta * best.w0 * m, 0.5 * stiffness, 0.5 * stiffness, 0.0, 0.0};
  for (int i = 0; i < kParameters; ++i)
    if (!given[i]) values[i] = start[i];
  return values;
}

ModelPtr MakeBoucWenOscillatorModel() {
  return std::make_shared<ModelFor<BoucWenOscillatorModel>>();
}

}  // namespace pzt::identify

#include "pzt/identify/piezo_stage.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Dense>

#include "pzt/core/errors.hpp"
#include "pzt/identify/model_cost.hpp"
#include "pzt/identify/plausibility.hpp"
#include "pzt/io/json_io.hpp"

namespace pzt::identify {

namespace {

constexpr const char* kIdentifiability =
    "with only voltage and displacement measured, the response depends on m, b and k only "
    "through m/k and b/k (the mechanics have unit DC gain), so a fit of all three has a flat "
    "direction. Fix one of them, e.g. --fix k=3e5; the fit then estimates m/k and b/k";

struct Candidate {
  std::vector<double> values;
  double sse = std::numeric_limits<double>::infinity();
};

// A stage-sized d for the grid's simulations: |x| stays below the divergence limit.
constexpr double kUnitD_m_per_V = 1e-6;

// The free response of the mechanics m x'' + b x' + k x = 0 at time t after the start: the two
// solutions e^(p1 t), e^(p2 t) (overdamped) or e^(s t) cos(w t), e^(s t) sin(w t).
std::array<double, 2> FreeResponse(const double* p, double t) {
  const double m = p[PiezoStage::kM], b = p[PiezoStage::kB], k = p[PiezoStage::kK];
  const double disc = b * b - 4 * m * k;
  if (disc >= 0) {
    const double root = std::sqrt(disc);
    return {std::exp(-(b + root) / (2 * m) * t), std::exp(-(b - root) / (2 * m) * t)};
  }
  const double decay = std::exp(-b / (2 * m) * t), w = std::sqrt(-disc) / (2 * m);
  return {decay * std::cos(w * t), decay * std::sin(w * t)};
}

// The grid scores a candidate with d and the offset at their least-squares values (unless d is
// given): for fixed mechanics and loop shape the response is linear in d, since h scales with d
// (h -> g h solves the hysteresis equation for d -> g d when beta, gamma -> g^(1-n) beta, gamma,
// which is no change at n = 1) and in the offset. A window (its state at the first sample
// unknown) also gets the two free responses of the mechanics at their least-squares weights:
// whatever x0 and v0 it starts from, the mechanics' part of the transient is then no misfit,
// so a slow stage (b/k comparable with the log) is not ranked by how well it mimics a start
// from rest.
void Score(const SampledSignal& input, const std::vector<double>& y, bool d_free,
           const SimulationInput& setup, bool window, Candidate* c) {
  std::vector<double> p = c->values;
  if (d_free) p[PiezoStage::kD] = kUnitD_m_per_V;
  const size_t n = y.size();
  const double state0[3] = {0.0, 0.0, 0.0};
  SimulationInput in = setup;
  in.input = &input;
  // A window is scored from its second tenth on: the grid starts its hysteresis from a guess,
  // and the loop needs some travel to forget it.
  const size_t from = window ? n / 10 : 0;
  std::vector<double> x(n, 0.0);
  if (!PiezoStage::Simulate(p.data(), in, state0, [&](size_t i, double xi, double) { x[i] = xi; }))
    return;
  // Columns: the unit-d response (or the given d's), the offset, and for a window the free
  // responses; each scaled to unit norm for the QR.
  const int columns = window ? 4 : 2;
  const Eigen::Index rows = static_cast<Eigen::Index>(n - from);
  Eigen::MatrixXd a(rows, columns);
  Eigen::VectorXd target(rows);
  const std::vector<double>& t = input.times();
  for (size_t i = from; i < n; ++i) {
    const Eigen::Index r = static_cast<Eigen::Index>(i - from);
    a(r, 0) = x[i];
    a(r, 1) = 1.0;
    if (window) {
      const auto free = FreeResponse(p.data(), t[i] - t.front());
      a(r, 2) = free[0];
      a(r, 3) = free[1];
    }
    target(r) = d_free ? y[i] : y[i] - x[i];
  }
  if (!d_free) a.col(0).setZero();
  Eigen::VectorXd norm(columns);
  for (int j = 0; j < columns; ++j) {
    norm(j) = a.col(j).norm();
    if (norm(j) > 0 && std::isfinite(norm(j))) a.col(j) /= norm(j);
  }
  if (!a.allFinite()) return;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  qr.setThreshold(1e-10);
  const Eigen::VectorXd w = qr.solve(target);
  const double g = d_free ? w(0) / norm(0) : 1.0;
  if (!(g > 0) || !w.allFinite()) return;
  const double sse = (target - a * w).squaredNorm();
  if (sse < c->sse) {
    c->sse = sse;
    if (d_free) {
      c->values[PiezoStage::kD] = g * kUnitD_m_per_V;
      const double rescale = std::pow(g, 1.0 - p[PiezoStage::kN]);
      c->values[PiezoStage::kBeta] = p[PiezoStage::kBeta] * rescale;
      c->values[PiezoStage::kGamma] = p[PiezoStage::kGamma] * rescale;
    }
  }
}

}  // namespace

const std::string& PiezoStage::Tag() const {
  static const std::string tag = "piezo-stage";
  return tag;
}

const std::string& PiezoStage::Summary() const {
  static const std::string summary =
      "piezo stage: m x'' + b x' + k x = k (d u - h), Bouc-Wen h driven by the voltage u";
  return summary;
}

const std::string& PiezoStage::InputUnit() const {
  static const std::string unit = "V";
  return unit;
}

const std::vector<ParameterInfo>& PiezoStage::Parameters() const {
  const StageParams thesis;
  static const std::vector<ParameterInfo> params = {
      {"m", "kg", true, 1.0, true, thesis.m_kg, 2.0},
      {"b", "N s/m", true, 1.0, true, thesis.b_Ns_per_m, 2.0},
      {"k", "N/m", true, 1.0, false, thesis.k_N_per_m},
      {"d", "m/V", true, 1.0, true, thesis.d_m_per_V},
      {"alpha", "-", true, 1.0, true, thesis.alpha},
      {"beta", "1/V", true, 1.0, true, thesis.beta_per_V},
      {"gamma", "1/V", false, 1.0, true, thesis.gamma_per_V},
      // Bounded to [1, 4]: the kernel takes n >= 1 (below, the loop's slope is unbounded at
      // h = 0), and beyond 4 the loop is a corner the logs of a stage do not show. Not drawn by
      // the multi-start: beta and gamma have units 1/(V m^(n-1)), so a draw of n alone puts
      // them out of scale by orders of magnitude (the default start grids n with them).
      {"n", "-", true, 1.0, false, 1.0, 0.0, 1.0, 4.0},
  };
  return params;
}

const std::vector<ParameterInfo>& PiezoStage::InitialStates() const {
  // Under rest only h0 is free: x0 = d u(t0) - h0 and v0 = 0 follow from it.
  static const std::vector<ParameterInfo> states = {
      {"x0", "m", false, 1e-6, false, 0.0},
      {"v0", "m/s", false, 1e-3, false, 0.0},
      {"h0", "m", false, 1e-6, true, 0.0},
  };
  return states;
}

const std::vector<Combination>& PiezoStage::Identifiable() const {
  static const std::vector<Combination> combinations = {
      {"m_over_k_s2", "s^2", {{"m", 1.0}, {"k", -1.0}}},
      {"b_over_k_s", "s", {{"b", 1.0}, {"k", -1.0}}},
  };
  return combinations;
}

std::string PiezoStage::CheckFreeSet(const std::vector<bool>& free,
                                     const std::vector<double>& values) const {
  if (free[kM] && free[kB] && free[kK])
    throw InvalidArgument("m, b and k are all free: " + std::string(kIdentifiability));
  if (!(values[kN] >= 1.0)) ThrowViolation("piezo-stage n", values[kN], "n >= 1");
  std::ostringstream note;
  for (int i : {kM, kB, kK}) {
    if (free[i]) continue;
    note << Parameters()[i].name << " is fixed at " << values[i] << " " << Parameters()[i].unit
         << ": from voltage and displacement only m/k and b/k are identifiable, so the other "
            "two of m, b, k are estimated relative to it.";
    break;
  }
  return note.str();
}

double PiezoStage::FastestPole_rad_per_s(const std::vector<double>& v) const {
  return Pole(v[kM], v[kB], v[kK]);
}

std::vector<std::string> PiezoStage::Warnings(const std::vector<double>& v,
                                              const std::vector<bool>& free,
                                              double sample_interval_s) const {
  std::vector<std::string> warnings;
  std::ostringstream w;
  if (free[kAlpha] && v[kAlpha] < 1e-3) {
    w << "alpha = " << v[kAlpha]
      << ": the hysteresis is switched off (a degenerate minimum, or a log without loops); "
         "beta and gamma mean nothing here";
    warnings.push_back(w.str());
    w.str("");
  }
  const double pole = Pole(v[kM], v[kB], v[kK]);
  const double nyquist = M_PI / sample_interval_s;
  if ((free[kM] || free[kB]) && pole > nyquist) {
    w << "the fastest mechanical pole (" << pole << " rad/s) is beyond the Nyquist frequency of "
      << "the samples (" << nyquist
      << " rad/s): the log does not determine m/k, which absorbs whatever happens within a "
         "sample interval (a delay, the input between samples)";
    warnings.push_back(w.str());
  }
  return warnings;
}

std::vector<double> PiezoStage::Values(const StageParams& s) {
  return {s.m_kg,  s.b_Ns_per_m, s.k_N_per_m,   s.d_m_per_V,
          s.alpha, s.beta_per_V, s.gamma_per_V, s.n};
}

std::vector<std::string> PiezoStage::PlausibilityWarnings(const std::vector<double>& values,
                                                          const std::vector<StageLog>& logs) const {
  return ImplausibleUnitWarnings(Stage(values.data()), logs);
}

ModelExample PiezoStage::Example() const {
  ModelExample example;
  example.values = Values(StageParams{});
  example.refused = example.values;
  example.refused[kM] = 1e-6;  // a pole of 5.5e5 rad/s: 110 RK4 steps per sample, beyond 64
  // 0.3 s at 10 kHz, 40 V +- 20 V RMS over 2-400 Hz: loops and the lag.
  SetExampleMultisine(1e4, 3001, 40.0, 12.0, 2.0, 400.0, &example);
  example.noise_m = 1e-8;
  return example;
}

nlohmann::json PiezoStage::ParametersJson(const std::vector<double>& v) const {
  return StageToJson(Stage(v.data()));
}

std::vector<double> PiezoStage::DefaultStart(const std::vector<StageLog>& logs,
                                             const std::vector<bool>& given,
                                             std::vector<double> values, InitialStateKind initial,
                                             const ModelOptions& options) const {
  if (logs.empty()) throw InvalidArgument("DefaultStart: no logs");
  // Every parameter given: nothing to search (an explicit start is used as given).
  if (std::all_of(given.begin(), given.end(), [](bool g) { return g; })) return values;
  // Every k-th of the first 10000 samples of the first log, at most 2500: a start needs the
  // loop and the lag, not every sample, and the grid runs ~40 simulations.
  const StageLog& full = logs.front();
  const size_t window = std::min<size_t>(full.size(), 10000);
  const size_t stride = (window + 2499) / 2500;
  std::vector<double> t, u, y;
  for (size_t i = 0; i < window; i += stride) {
    t.push_back(full.t_s[i]);
    u.push_back(full.u_V[i]);
    y.push_back(full.y_m[i]);
  }
  const SampledSignal input(t, u, full.file);
  const auto [u_min, u_max] = std::minmax_element(u.begin(), u.end());
  const double range_V = std::max(*u_max - *u_min, 1e-9);
  const double dt = full.MedianInterval_s();
  const double duration = t.back() - t.front();
  // A log whose first state is unknown (estimate) is simulated from zero history (the state
  // is not known to the grid) and scored from its second tenth on (Score).
  const bool cut = initial == InitialStateKind::kEstimate;
  // The grid ranks candidates and needs no accuracy in the fast mode: RK4 steps up to
  // 2 / |fastest pole| (stable to 2.78, as the global search's screening) take a quarter of the
  // steps where the pole, not the sample interval, sets the step.
  ModelOptions grid_options = options;
  grid_options.stability_fraction = std::max(options.stability_fraction, 2.0);
  SimulationInput setup{&input, cut ? InitialStateKind::kZeroHistory : initial, &grid_options};

  // The slow mechanical time constant b/k over 2 sample intervals to 1/20 of the log (the fast
  // one 20 times shorter; the thesis stage has 27), then alpha and the saturation voltage
  // 1/(beta + gamma) over the input range, then (n free) the exponent n at the same voltage
  // scale of the loop. The scale of m, b, k is whichever of them is given; k by default.
  struct Shape {
    double tau_slow, alpha, beta_plus_gamma, beta_share, n;
  };
  const double d_simulated = given[kD] ? values[kD] : kUnitD_m_per_V;
  auto values_for = [&](const Shape& g, double d) {
    const double tau_fast = g.tau_slow / 20;
    const double b_over_k = g.tau_slow + tau_fast, m_over_k = g.tau_slow * tau_fast;
    double k = values[kK];
    if (!given[kK]) k = given[kM] ? values[kM] / m_over_k : given[kB] ? values[kB] / b_over_k : k;
    std::vector<double> v = values;
    // h saturates at alpha d / (beta + gamma)^(1/n); at the voltage scale 1 / beta_plus_gamma
    // of the loop that is (beta + gamma) = (alpha d)^(1-n) beta_plus_gamma^n (Score simulates
    // d_simulated and rescales beta and gamma with the fitted d).
    const double n = given[kN] ? values[kN] : g.n;
    const double shape = std::pow(g.alpha * d_simulated, 1.0 - n) * std::pow(g.beta_plus_gamma, n);
    const double guess[] = {m_over_k * k,
                            b_over_k * k,
                            k,
                            d,
                            g.alpha,
                            shape * g.beta_share,
                            shape * (1 - g.beta_share),
                            n};
    for (int i = 0; i < kParameters; ++i)
      if (!given[i]) v[i] = guess[i];
    return v;
  };
  const double tau_lo = 2 * dt, tau_hi = std::max(0.05 * duration, 4 * dt);
  Shape shape{std::sqrt(tau_lo * tau_hi), 0.3, 5.0 / range_V, 0.5, given[kN] ? values[kN] : 1.0};
  Candidate best{values_for(shape, 1e-6)};
  const bool d_free = !given[kD];
  Score(input, y, d_free, setup, cut, &best);
  auto try_shape = [&](const Shape& g) {
    Candidate c{values_for(g, best.values[kD])};
    Score(input, y, d_free, setup, cut, &c);
    if (c.sse < best.sse) {
      best = c;
      shape = g;
    }
  };
  // Coordinate search: the lag, then the loop (alpha, saturation voltage, beta's share), then
  // the lag again for the new loop.
  const bool lag_given = given[kM] && given[kB];
  const int lag_steps = 8;
  if (!lag_given)
    for (int i = 0; i < lag_steps; ++i)
      try_shape({tau_lo * std::pow(tau_hi / tau_lo, i / double(lag_steps - 1)), shape.alpha,
                 shape.beta_plus_gamma, shape.beta_share, shape.n});
  const Shape base = shape;
  // With the loop given (a re-gridding of the mechanics) its 27 shapes are one candidate.
  const bool loop_given = given[kAlpha] && given[kBeta] && given[kGamma];
  if (!loop_given)
    for (double alpha : {0.1, 0.3, 0.6})
      for (double saturations : {2.0, 5.0, 12.0})
        for (double share : {0.25, 0.5, 0.75})
          try_shape({base.tau_slow, alpha, saturations / range_V, share, base.n});
  if (!given[kN]) {
    const Shape loop = shape;
    for (double n : {1.25, 1.6, 2.0, 2.6, 3.3}) {
      Shape g = loop;
      g.n = n;
      try_shape(g);
    }
  }
  if (!lag_given) {
    const Shape loop = shape;
    for (double factor : {0.5, 0.7, 1.4, 2.0}) {
      Shape g = loop;
      g.tau_slow *= factor;
      try_shape(g);
    }
  }
  if (!std::isfinite(best.sse))
    throw InvalidArgument(full.file + ": no default start simulates this log; give start values");
  return best.values;
}

ModelPtr MakePiezoStageModel() { return std::make_shared<ModelFor<PiezoStage>>(); }

}  // namespace pzt::identify

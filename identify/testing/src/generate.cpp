#include "pzt/identify/testing/generate.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "pzt/core/errors.hpp"
#include "pzt/core/simulation.hpp"

namespace pzt::identify {

Excitation ParseExcitation(const std::string& name) {
  return ParseName(kExcitationNames, "excitation", name);
}
std::string ExcitationName(Excitation kind) { return NameOf(kExcitationNames, kind); }

void GenerateOptions::Validate() const {
  if (!(rate_Hz > 0 && std::isfinite(rate_Hz)))
    ThrowViolation("GenerateOptions::rate_Hz", rate_Hz, "rate_Hz > 0");
  if (!(duration_s * rate_Hz >= 10))
    ThrowViolation("GenerateOptions::duration_s", duration_s, "duration_s * rate_Hz >= 10");
  if (!(max_voltage_V > 0)) ThrowViolation("GenerateOptions::max_voltage_V", max_voltage_V, "> 0");
  if (!(noise_m >= 0)) ThrowViolation("GenerateOptions::noise_m", noise_m, "noise_m >= 0");
  if (!(window_lead_s >= 0))
    ThrowViolation("GenerateOptions::window_lead_s", window_lead_s, "window_lead_s >= 0");
  if (delay_samples < 0) ThrowViolation("GenerateOptions::delay_samples", delay_samples, ">= 0");
}

SignalPtr MakeExcitation(const GenerateOptions& o) {
  std::mt19937_64 rng(o.seed ^ 0x9e3779b97f4a7c15ull);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double top = o.max_voltage_V;
  switch (o.excitation) {
    case Excitation::kTriangle:  // 0 -> top -> 0 at 5 Hz: loops and mechanical lag
      return std::make_shared<TriangleSignal>(top, 5.0);
    case Excitation::kRandomTriangles: {
      // Corners every 20-100 ms at random levels: minor loops of every size.
      std::vector<double> t = {0.0}, u = {0.0};
      while (t.back() < o.duration_s) {
        t.push_back(t.back() + 0.02 + 0.08 * unit(rng));
        u.push_back(top * (u.size() % 2 ? 0.3 + 0.7 * unit(rng) : 0.3 * unit(rng)));
      }
      return std::make_shared<SampledSignal>(t, u, "random-triangles");
    }
    case Excitation::kMultisine: {
      std::vector<SineComponent> c;
      const double freqs[] = {2.0, 7.0, 23.0, 61.0, 150.0};
      const double weights[] = {0.5, 0.25, 0.12, 0.08, 0.05};
      for (int i = 0; i < 5; ++i)
        c.push_back({0.5 * top * weights[i], freqs[i], 2 * M_PI * unit(rng)});
      return std::make_shared<MultisineSignal>(c, 0.5 * top);
    }
    case Excitation::kChirp:
      return std::make_shared<ChirpSignal>(0.45 * top, 1.0, 200.0, o.duration_s, 0.5 * top);
  }
  throw InvalidArgument("MakeExcitation: unknown excitation");
}

namespace {

// The sampled voltage held from each sample to the next (a DAC's zero-order hold): a jump at
// every sample time, which is therefore a breakpoint.
class HeldSamples : public Signal {
 public:
  HeldSamples(std::vector<double> t, std::vector<double> u) : t_(std::move(t)), u_(std::move(u)) {}
  SignalSample At(double t, Side side) const override {
    auto it = std::upper_bound(t_.begin(), t_.end(), t);
    size_t i = it == t_.begin() ? 0 : size_t(it - t_.begin()) - 1;
    if (side == Side::kLeft && i > 0 && t == t_[i]) --i;
    return {u_[i], 0.0};
  }
  double NextBreakpoint(double t) const override {
    const auto it = std::upper_bound(t_.begin(), t_.end(), t);
    return it == t_.end() ? kNoBreakpoint : *it;
  }
  nlohmann::json ToJson() const override { return {{"kind", "held-samples"}}; }

 private:
  std::vector<double> t_, u_;
};

}  // namespace

GeneratedStart ParseGeneratedStart(const std::string& name) {
  return ParseName(kGeneratedStartNames, "generated start", name);
}
std::string GeneratedStartName(GeneratedStart start) { return NameOf(kGeneratedStartNames, start); }

StageLog GenerateLog(const StageParams& truth, const GenerateOptions& o) {
  o.Validate();
  Validate(truth);
  const SignalPtr excitation = MakeExcitation(o);
  const size_t n = static_cast<size_t>(std::llround(o.duration_s * o.rate_Hz)) + 1;
  const double dt = 1.0 / o.rate_Hz;
  StageLog log;
  log.file = "generated:" + ExcitationName(o.excitation);
  // The truth runs on its own clock tau from rest at 0 V (h = 0); the log is its samples from
  // tau = lead on. Samples before the lead feed a delayed sensor.
  const size_t lead = o.start == GeneratedStart::kWindow
                          ? static_cast<size_t>(std::llround(o.window_lead_s * o.rate_Hz))
                      : o.start == GeneratedStart::kZeroHistory
                          ? static_cast<size_t>(std::max(o.delay_samples, 0)) + 1
                          : 0;
  // Zero-history: the excitation from a time where it is at least 20 % of the maximum.
  double shift_s = 0.0;
  if (o.start == GeneratedStart::kZeroHistory)
    while (excitation->Value(shift_s) < 0.2 * o.max_voltage_V && shift_s < o.duration_s)
      shift_s += 0.1 * dt;
  // A raised-cosine fade-in over the first 50 ms (rest, window): the truth starts at rest with
  // h = 0, which is the model's equilibrium only at u = 0.
  const double fade_s = 0.05;
  std::vector<double> tau, u;
  for (size_t j = 0; j < lead + n; ++j) {
    const double t = double(j) * dt;
    double v = 0.0;
    if (o.start == GeneratedStart::kZeroHistory) {
      if (j >= lead) v = excitation->Value(double(j - lead) * dt + shift_s);
    } else {
      const double w = t < fade_s ? 0.5 * (1.0 - std::cos(M_PI * t / fade_s)) : 1.0;
      v = w * excitation->Value(t);
    }
    // Linear input: the jump of a zero-history start takes 1e-4 of a sample interval.
    if (o.start == GeneratedStart::kZeroHistory && j == lead && lead > 0 &&
        o.hold == InputHold::kLinear) {
      tau.push_back(t - 1e-4 * dt);
      u.push_back(0.0);
    }
    tau.push_back(t);
    u.push_back(v);
    if (j >= lead) {
      log.t_s.push_back(t - double(lead) * dt);
      log.u_V.push_back(v);
    }
  }
  LoopSpec<double> spec;
  spec.plant = truth;
  spec.model = truth;
  spec.controller.mode = LoopMode::kOpenLoop;
  if (o.hold == InputHold::kZeroOrderHold)
    spec.reference = std::make_shared<HeldSamples>(tau, u);
  else
    spec.reference = std::make_shared<SampledSignal>(tau, u, log.file);
  spec = PrepareLoopSpec(spec);
  SimulationOptions sim;
  sim.t_end_s = double(lead + n - 1) * dt;
  sim.integrator.relative_tolerance = 1e-10;
  sim.integrator.absolute_tolerance = 1e-10;
  sim.output.interval_s = dt;
  std::vector<double> x;  // the truth at tau = j dt
  const SimulationResult result = SimulateLoop(spec, sim, [&](const LoopSample<double>& s) {
    if (x.size() < lead + n && std::abs(s.t_s - double(x.size()) * dt) < 1e-6 * dt)
      x.push_back(s.x_m);
  });
  if (!result.ok() || x.size() != lead + n)
    throw InvalidArgument(
        "GenerateLog: the truth simulation failed (" + IntegrationStatusName(result.stats.status) +
        ", " + std::to_string(x.size()) + " of " + std::to_string(lead + n) + " samples)");
  std::mt19937_64 rng(o.noise_seed != 0 ? o.noise_seed : o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (size_t i = 0; i < n; ++i) {
    const long j = std::max(0L, long(lead + i) - long(o.delay_samples));
    const double noise = o.noise_m > 0 ? o.noise_m * normal(rng) : 0.0;
    log.y_m.push_back(x[j] + o.offset_m + o.drift_m_per_s * log.t_s[i] + noise);
  }
  return log;
}

}  // namespace pzt::identify

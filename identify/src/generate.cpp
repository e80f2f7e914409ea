#include "pzt/identify/generate.hpp"

#include <cmath>
#include <random>

#include "pzt/core/errors.hpp"
#include "pzt/core/simulation.hpp"

namespace pzt::identify {

Excitation ParseExcitation(const std::string& name) {
  for (Excitation e : {Excitation::kTriangle, Excitation::kRandomTriangles, Excitation::kMultisine,
                       Excitation::kChirp})
    if (ExcitationName(e) == name) return e;
  throw InvalidArgument("unknown excitation '" + name +
                        "'; valid: triangle, random-triangles, multisine, chirp");
}

std::string ExcitationName(Excitation kind) {
  switch (kind) {
    case Excitation::kTriangle:
      return "triangle";
    case Excitation::kRandomTriangles:
      return "random-triangles";
    case Excitation::kMultisine:
      return "multisine";
    case Excitation::kChirp:
      return "chirp";
  }
  return "?";
}

void GenerateOptions::Validate() const {
  if (!(rate_Hz > 0 && std::isfinite(rate_Hz)))
    ThrowViolation("GenerateOptions::rate_Hz", rate_Hz, "rate_Hz > 0");
  if (!(duration_s * rate_Hz >= 10))
    ThrowViolation("GenerateOptions::duration_s", duration_s, "duration_s * rate_Hz >= 10");
  if (!(max_voltage_V > 0)) ThrowViolation("GenerateOptions::max_voltage_V", max_voltage_V, "> 0");
  if (!(noise_m >= 0)) ThrowViolation("GenerateOptions::noise_m", noise_m, "noise_m >= 0");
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

StageLog GenerateLog(const StageParams& truth, const GenerateOptions& o) {
  o.Validate();
  Validate(truth);
  const SignalPtr excitation = MakeExcitation(o);
  const size_t n = static_cast<size_t>(std::llround(o.duration_s * o.rate_Hz)) + 1;
  StageLog log;
  log.file = "generated:" + ExcitationName(o.excitation);
  // A raised-cosine fade-in over the first 50 ms: the truth starts at rest with h = 0, which is
  // the model's equilibrium only at u = 0.
  const double fade_s = 0.05;
  for (size_t i = 0; i < n; ++i) {
    const double t = double(i) / o.rate_Hz;
    const double w = t < fade_s ? 0.5 * (1.0 - std::cos(M_PI * t / fade_s)) : 1.0;
    log.t_s.push_back(t);
    log.u_V.push_back(w * excitation->Value(t));
  }
  // The model sees the sampled voltage (linear between samples); so does the truth.
  LoopSpec<double> spec;
  spec.plant = truth;
  spec.model = truth;
  spec.controller.mode = LoopMode::kOpenLoop;
  spec.reference = std::make_shared<SampledSignal>(log.t_s, log.u_V, log.file);
  spec = PrepareLoopSpec(spec);
  SimulationOptions sim;
  sim.t_end_s = log.t_s.back();
  sim.integrator.relative_tolerance = 1e-10;
  sim.integrator.absolute_tolerance = 1e-10;
  sim.output.interval_s = 1.0 / o.rate_Hz;
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto noise = [&](std::mt19937_64& r) { return o.noise_m > 0 ? o.noise_m * normal(r) : 0.0; };
  const SimulationResult result = SimulateLoop(spec, sim, [&](const LoopSample<double>& s) {
    if (log.y_m.size() < n) log.y_m.push_back(s.x_m + o.offset_m + noise(rng));
  });
  if (!result.ok() || log.y_m.size() != n)
    throw InvalidArgument(
        "GenerateLog: the truth simulation failed (" + IntegrationStatusName(result.stats.status) +
        ", " + std::to_string(log.y_m.size()) + " of " + std::to_string(n) + " samples)");
  return log;
}

}  // namespace pzt::identify

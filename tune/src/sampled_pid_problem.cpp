#include "pzt/tune/sampled_pid_problem.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "pzt/core/errors.hpp"
#include "pzt/core/hysteresis.hpp"
#include "pzt/core/stage_hysteresis.hpp"
#include "pzt/io/signal_spec.hpp"
#include "pzt/tune/robust_problem.hpp"

namespace pzt::tune {

namespace {

// What Analyse reads of a run's trace, gathered sample by sample so that no trace is kept: the
// last sample, the range of u, the peak of x, and the ringing from the arrival (ArrivalTime:
// the last entry into the band, so both windows restart whenever x leaves it) and from
// max(arrival, t_end / 2) (LateChatter_V). The same sums in the same order as the trace's
// functions, so the results are the same to the bit.
class RunStatistics : public SampledMonitor {
 public:
  RunStatistics(double target_m, double band_m, double half_t_end_s)
      : target_m_(target_m), band_m_(band_m), half_t_end_s_(half_t_end_s) {}

  void Sample(const LoopSample<double>& s) override {
    last_ = s;
    ++samples_;
    u_min_V = std::min(u_min_V, s.u_V);
    u_max_V = std::max(u_max_V, s.u_V);
    peak_m = samples_ == 1 ? s.x_m : std::max(peak_m, s.x_m);
    if (!(std::abs(s.x_m - target_m_) <= band_m_)) {
      settled_ = false;
      ringing_.Clear();
      chatter_.Clear();
      return;
    }
    if (!settled_) arrival_s_ = s.t_s;
    settled_ = true;
    ringing_.Add(s.t_s, s.u_V);
    if (s.t_s >= half_t_end_s_) chatter_.Add(s.t_s, s.u_V);
  }

  long samples() const { return samples_; }
  const LoopSample<double>& last() const { return last_; }
  // ArrivalTime: the last sample's time if the run ends outside the band.
  double arrival_s() const { return settled_ ? arrival_s_ : last_.t_s; }
  Ringing ringing() const { return ringing_.Result(arrival_s()); }
  double chatter_V() const {
    return chatter_.Result(std::max(arrival_s(), half_t_end_s_)).peak_to_peak_V;
  }

  double u_min_V = std::numeric_limits<double>::infinity(), u_max_V = -u_min_V, peak_m = 0.0;

 private:
  double target_m_, band_m_, half_t_end_s_;
  long samples_ = 0;
  LoopSample<double> last_{};
  bool settled_ = false;
  double arrival_s_ = 0.0;
  RingingWindow ringing_, chatter_;
};

}  // namespace

void SensorOptions::Validate() const {
  if (!(noise_rms_m >= 0 && std::isfinite(noise_rms_m)))
    ThrowViolation("SensorOptions::noise_rms_m", noise_rms_m, "finite and >= 0");
  if (!(quantum_m >= 0 && std::isfinite(quantum_m)))
    ThrowViolation("SensorOptions::quantum_m", quantum_m, "finite and >= 0");
}

SampledController WithSensor(SampledController law, const SensorOptions& sensor,
                             std::uint64_t seed) {
  if (!sensor.active()) return law;
  auto rng = std::make_shared<std::mt19937_64>(seed);
  return [law = std::move(law), sensor, rng](double t_s, double u_ref_V, double x_m) {
    double y = x_m + (sensor.noise_rms_m > 0 ? sensor.noise_rms_m * StandardNormal(*rng) : 0.0);
    if (sensor.quantum_m > 0) y = sensor.quantum_m * std::round(y / sensor.quantum_m);
    return law(t_s, u_ref_V, y);
  };
}

double NoiseLimitedDerivativeFilter(double kd_s, double d_m_per_V, double noise_rms_m, double ts,
                                    double budget_rms_V) {
  if (!(budget_rms_V > 0)) ThrowViolation("derivative noise budget", budget_rms_V, "> 0");
  const double sigma = noise_rms_m / std::abs(d_m_per_V);
  const auto noise = [&](double tf) {
    return std::abs(kd_s) / (tf + ts) * sigma * std::sqrt(2.0 / (1.0 + tf / (tf + ts)));
  };
  if (noise(ts) <= budget_rms_V) return ts;
  double lo = ts, hi = ts;
  while (noise(hi) > budget_rms_V && hi < 1e3) hi *= 2.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = std::sqrt(lo * hi);
    (noise(mid) > budget_rms_V ? lo : hi) = mid;
  }
  return hi;
}

double LateChatter_V(const Trace& trace, double target_m, double t_end_s) {
  if (trace.t_s.empty()) return 0.0;
  const double from = std::max(ArrivalTime(trace.t_s, trace.x_m, target_m), 0.5 * t_end_s);
  return MeasureRinging(trace.t_s, trace.u_V, from).peak_to_peak_V;
}

void SampledObjectiveOptions::Validate() const {
  objective.Validate();
  sensor.Validate();
  if (!(sample_time_s > 0 && std::isfinite(sample_time_s)))
    ThrowViolation("SampledObjectiveOptions::sample_time_s", sample_time_s, "finite and > 0");
  if (!(max_du_rms_V_per_s > 0))
    ThrowViolation("SampledObjectiveOptions::max_du_rms_V_per_s", max_du_rms_V_per_s, "> 0");
  if (!(ringing_penalty > 0 && std::isfinite(ringing_penalty)))
    ThrowViolation("SampledObjectiveOptions::ringing_penalty", ringing_penalty, "finite and > 0");
  if (!(max_peak_to_peak_V > 0))
    ThrowViolation("SampledObjectiveOptions::max_peak_to_peak_V", max_peak_to_peak_V, "> 0");
  if (!(max_crossover_rad_per_s > 0))
    ThrowViolation("SampledObjectiveOptions::max_crossover_rad_per_s", max_crossover_rad_per_s,
                   "> 0");
  for (const auto& s : objective.scenarios)
    if (!(s.t_end_s > sample_time_s))
      ThrowViolation("Scenario::t_end_s", s.t_end_s, "> the sample time");
}

bool SampledObjectiveOptions::HasMarginConstraints() const {
  return objective.HasMarginConstraints() || std::isfinite(max_crossover_rad_per_s);
}

SampledPidProblem::SampledPidProblem(const StageParams& plant, double model_d_m_per_V,
                                     SampledLawFactory factory, SampledObjectiveOptions options,
                                     Bounds bounds)
    : plant_(plant),
      model_d_m_per_V_(model_d_m_per_V),
      factory_(std::move(factory)),
      options_(std::move(options)),
      bounds_(std::move(bounds)) {
  options_.Validate();
  Validate(plant_);
  bounds_.Validate("gain bounds");
  if (bounds_.size() != 3) ThrowViolation("gain bounds size", bounds_.size(), "== 3 (Kp, Ki, Kd)");
  if (!factory_) throw InvalidArgument("SampledPidProblem: no control law factory");
  for (const auto& s : options_.objective.scenarios) {
    references_.push_back(ParseSignalSpec(s.spec));
    is_step_.push_back(references_.back()->ToJson().at("kind") == "step");
  }
}

SampledAnalysis SampledPidProblem::Analyse(const PidGains& gains) const {
  const PidObjectiveOptions& o = options_.objective;
  const double factor = ErrorUnitFactor(o.error_unit, model_d_m_per_V_);
  SampledAnalysis a;
  a.u_min_seen_V = std::numeric_limits<double>::infinity();
  a.u_max_seen_V = -a.u_min_seen_V;
  double total = 0.0;
  bool have_overshoot = false;
  for (size_t i = 0; i < references_.size(); ++i) {
    const Scenario& s = o.scenarios[i];
    const double target_m = model_d_m_per_V_ * references_[i]->Value(s.t_end_s);
    RunStatistics run(target_m, 0.02 * std::abs(target_m), 0.5 * s.t_end_s);
    const SampledDataResult r = Run(gains, i, &run);
    const double reached = run.samples() == 0 ? 0.0 : run.last().t_s + options_.sample_time_s;
    if (r.status != IntegrationStatus::kSuccess || !std::isfinite(r.indices[IndexKind::kIAE])) {
      a.diverged = true;
      a.cost = a.raw_cost = kDivergedCost * (2.0 - std::clamp(reached / s.t_end_s, 0.0, 1.0));
      return a;
    }
    const Indices indices = r.indices.Scaled(factor);
    a.indices.push_back(indices);
    total += s.weight * indices.Get(o.index, o.weights);
    if (i == 0 && run.samples() > 0)
      a.final_state = {run.last().h_m, run.last().hhat_m, run.last().u_V};
    a.u_min_seen_V = std::min(a.u_min_seen_V, run.u_min_V);
    a.u_max_seen_V = std::max(a.u_max_seen_V, run.u_max_V);
    if (is_step_[i] && run.samples() > 0) {
      const double os = 100.0 * (run.peak_m - target_m) / std::abs(target_m);
      if (!have_overshoot || os > a.overshoot_pct) a.overshoot_pct = os;
      have_overshoot = true;
      const Ringing ringing = run.ringing();
      if (ringing.du_rms_V_per_s > a.ringing.du_rms_V_per_s) a.ringing = ringing;
      a.chatter_V = std::max(a.chatter_V, run.chatter_V());
    }
  }
  a.raw_cost = a.cost = total;
  if (have_overshoot && a.overshoot_pct > o.max_overshoot_pct)
    a.cost *= 1.0 + o.overshoot_penalty_per_pct * (a.overshoot_pct - o.max_overshoot_pct);
  if (a.ringing.du_rms_V_per_s > options_.max_du_rms_V_per_s)
    a.cost *= 1.0 + options_.ringing_penalty *
                        (a.ringing.du_rms_V_per_s / options_.max_du_rms_V_per_s - 1.0);
  if (a.chatter_V > options_.max_peak_to_peak_V)
    a.cost *= 1.0 + options_.ringing_penalty * (a.chatter_V / options_.max_peak_to_peak_V - 1.0);
  if (options_.HasMarginConstraints()) {
    a.margins = SampledMargins(gains, a.final_state);
    a.has_margins = true;
    const LoopMargins& m = a.margins;
    if (!m.closed_loop_stable) {
      a.cost = std::max(a.cost, kDivergedCost);
      return a;
    }
    const double k = o.margin_penalty_per_pct * 100.0;
    if (std::isfinite(o.min_phase_margin_deg) && m.phase_margin_deg < o.min_phase_margin_deg)
      a.cost *= 1.0 + k * (o.min_phase_margin_deg - m.phase_margin_deg) / o.min_phase_margin_deg;
    if (std::isfinite(o.max_sensitivity) && m.sensitivity_peak > o.max_sensitivity)
      a.cost *= 1.0 + k * (m.sensitivity_peak - o.max_sensitivity) / o.max_sensitivity;
    const double wc_max = options_.max_crossover_rad_per_s;
    if (std::isfinite(wc_max) && m.gain_crossover_rad_per_s > wc_max)
      a.cost *= 1.0 + k * (m.gain_crossover_rad_per_s - wc_max) / wc_max;
  }
  return a;
}

SampledDataResult SampledPidProblem::Run(const PidGains& gains, size_t i) const {
  return Run(gains, i, nullptr);
}

SampledDataResult SampledPidProblem::Run(const PidGains& gains, size_t i,
                                         SampledMonitor* monitor) const {
  const Scenario& s = options_.objective.scenarios.at(i);
  SimulationOptions sim;
  sim.t_end_s = s.t_end_s;
  sim.integrator = options_.objective.integrator;
  // Each scenario has its own noise sequence, the same for every candidate.
  const SampledController law = WithSensor(factory_(gains), options_.sensor,
                                           options_.sensor.seed + 0x9E3779B97F4A7C15ull * i);
  return SimulateSampledData(plant_, model_d_m_per_V_, references_[i], law, options_.sample_time_s,
                             sim, options_.initial_state, monitor == nullptr, monitor);
}

LoopMargins SampledPidProblem::SampledMargins(const PidGains& gains, const OperatingPoint& point,
                                              std::vector<SampledLoopResponse>* branches,
                                              double memory_s) const {
  const auto coefficients = HysteresisCoefficients<double>::FromStage(plant_);
  const double u_ref = references_.front()->Value(options_.objective.scenarios.front().t_end_s);
  const LawMaker make = [&] { return factory_(gains); };
  LoopMargins worst;
  if (branches) branches->clear();
  for (const double sign : {1.0, -1.0}) {
    const double slope = PlantHysteresisSlope(plant_, coefficients, point.h_m, sign);
    const SampledLoopResponse r =
        LineariseSampledLoop(plant_, slope, make, u_ref, model_d_m_per_V_ * u_ref,
                             options_.sample_time_s, sign, 0.02, memory_s);
    LoopMargins m = ComputeSampledMargins(r);
    m.plant_slope = slope;
    m.branch = sign > 0 ? "rising" : "falling";
    if (branches) branches->push_back(r);
    worst = sign > 0 ? m : Worse(worst, m);
  }
  return worst;
}

double SampledPidProblem::Evaluate(const std::vector<double>& x, const EvaluationRequest&) const {
  return Analyse({x[0], x[1], x[2]}).cost;
}

}  // namespace pzt::tune

#include "pzt/identify/testing/truth_suite.hpp"

#include <chrono>
#include <cmath>
#include <random>
#include <sstream>

#include "pzt/identify/piezo_stage.hpp"

namespace pzt::identify {

std::string SuiteCase::Label() const {
  std::ostringstream out;
  out << index << " " << ExcitationName(generate.excitation) << " "
      << GeneratedStartName(generate.start) << " " << generate.rate_Hz / 1000 << " kHz";
  if (generate.hold == InputHold::kZeroOrderHold) out << " zoh";
  if (generate.delay_samples > 0) out << " delay=" << generate.delay_samples;
  if (generate.drift_m_per_s != 0) out << " drift=" << generate.drift_m_per_s * 1e6 << "um/s";
  return out.str();
}

SuiteCase MakeSuiteCase(int index, uint64_t seed) {
  SuiteCase c;
  c.index = index;
  std::mt19937_64 rng(seed * 0x9e3779b97f4a7c15ull + uint64_t(index));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto factor = [&] { return std::exp2(3.0 * unit(rng) - 1.5); };
  StageParams& s = c.truth;
  s.m_kg *= factor();
  s.b_Ns_per_m *= factor();
  s.k_N_per_m *= factor();
  s.d_m_per_V *= factor();
  s.alpha *= factor();
  s.beta_per_V *= factor();
  s.gamma_per_V *= factor();
  GenerateOptions& g = c.generate;
  g.excitation = static_cast<Excitation>(index % 4);
  g.start = static_cast<GeneratedStart>((index / 4) % 3);
  g.rate_Hz = (index / 12) % 2 ? 2000.0 : 10000.0;
  g.duration_s = 1.0;
  g.noise_m = 1e-8;
  g.offset_m = 40e-6 * (unit(rng) - 0.5);
  g.seed = seed * 1000 + uint64_t(index);
  if (unit(rng) < 0.25) g.hold = InputHold::kZeroOrderHold;
  if (unit(rng) < 1.0 / 6) {
    g.delay_samples = 1 + static_cast<int>(3 * unit(rng));
    c.free_delay = true;
  }
  if (unit(rng) < 1.0 / 6) {
    g.drift_m_per_s = 4e-6 * (unit(rng) - 0.5);
    c.free_drift = true;
  }
  return c;
}

const std::array<std::string, kIdentifiable>& IdentifiableNames() {
  static const std::array<std::string, kIdentifiable> names = {"m/k",   "b/k",  "d",
                                                               "alpha", "beta", "gamma"};
  return names;
}

std::array<double, kIdentifiable> IdentifiableValues(const StageParams& s) {
  return {s.m_kg / s.k_N_per_m, s.b_Ns_per_m / s.k_N_per_m, s.d_m_per_V, s.alpha, s.beta_per_V,
          s.gamma_per_V};
}

bool IdentifiableInterval(const IdentifyResult& r, int i, bool simultaneous, double* low,
                          double* high) {
  const Uncertainty& u = r.uncertainty;
  if (!u.Reported()) return false;
  if (i < 2) {
    const auto* c = u.Combination(i == 0 ? "m_over_k_s2" : "b_over_k_s");
    if (!c || !std::isfinite(c->std_error)) return false;
    *low = simultaneous ? c->simultaneous_low : c->ci_low;
    *high = simultaneous ? c->simultaneous_high : c->ci_high;
    return !std::isnan(*low) && !std::isnan(*high);
  }
  const std::string name = i == 2 ? "d" : i == 3 ? "alpha" : i == 4 ? "beta" : "gamma";
  for (size_t j = 0; j < u.names.size(); ++j)
    if (u.names[j] == name) {
      *low = simultaneous ? u.simultaneous_low[j] : u.ci_low[j];
      *high = simultaneous ? u.simultaneous_high[j] : u.ci_high[j];
      return !std::isnan(*low) && !std::isnan(*high);  // an unbounded end is infinite
    }
  return false;
}

ParameterSpec CaseSpec(const SuiteCase& c) {
  ParameterSpec spec;
  if (c.free_delay) spec.Free("delay");
  if (c.free_drift) spec.Free("drift");
  return spec;
}

IdentifyOptions CaseOptions(const SuiteCase& c, const IdentifyOptions& base) {
  IdentifyOptions options = base;
  options.model.input_hold = c.generate.hold;
  return options;
}

IdentifyResult FitFromTruth(const SuiteCase& c, const StageLog& log, const IdentifyOptions& base) {
  ParameterSpec at_truth = CaseSpec(c);
  // k fixed where the default fixes it, m and b scaled to keep m/k and b/k.
  const double k = at_truth.Setting("k").value;
  const double scale = k / c.truth.k_N_per_m;
  at_truth.SetStart("m", c.truth.m_kg * scale);
  at_truth.SetStart("b", c.truth.b_Ns_per_m * scale);
  for (const char* name : {"d", "alpha", "beta", "gamma"})
    at_truth.SetStart(name, GetStageParameter(c.truth, name));
  if (c.free_delay) at_truth.SetStart("delay", c.generate.delay_samples / c.generate.rate_Hz);
  if (c.free_drift) at_truth.SetStart("drift", c.generate.drift_m_per_s);
  IdentifyOptions local = CaseOptions(c, base);
  local.multistart = 0;
  local.screening_starts = 0;
  // ... in the initial-state kind the log was generated with.
  local.initial_state = c.generate.start == GeneratedStart::kWindow ? InitialStateChoice::kEstimate
                        : c.generate.start == GeneratedStart::kZeroHistory
                            ? InitialStateChoice::kZeroHistory
                            : InitialStateChoice::kRest;
  return Identify({log}, at_truth, local);
}

CoverageCount MeasureCoverage(const SuiteCase& c, int draws, const IdentifyOptions& options) {
  CoverageCount count;
  const auto truth = IdentifiableValues(c.truth);
  for (int draw = 0; draw < draws; ++draw) {
    SuiteCase noisy = c;
    noisy.generate.noise_seed =
        c.generate.seed * 7919 + 104729 + uint64_t(draw);  // not the suite's
    CountCoverage(FitFromTruth(noisy, GenerateLog(noisy.truth, noisy.generate), options), truth,
                  &count);
  }
  return count;
}

void CountCoverage(const IdentifyResult& fit, const std::array<double, kIdentifiable>& truth,
                   CoverageCount* count) {
  ++count->draws;
  if (!fit.uncertainty.Reported()) return;
  ++count->with_intervals;
  bool all_marginal = true, all_simultaneous = true;
  const auto fitted = IdentifiableValues(PiezoStage::Stage(fit.values.data()));
  std::array<double, kIdentifiable> z;
  for (int i = 0; i < kIdentifiable; ++i) {
    double low = NAN, high = NAN;
    z[i] = IdentifiableInterval(fit, i, false, &low, &high) && low > 0 && high > low
               ? std::log(fitted[i] / truth[i]) / (std::log(high / low) / (2 * 1.96))
               : NAN;
  }
  count->z.push_back(z);
  for (int i = 0; i < kIdentifiable; ++i) {
    for (const bool simultaneous : {false, true}) {
      double low = NAN, high = NAN;
      const bool covered = IdentifiableInterval(fit, i, simultaneous, &low, &high) &&
                           low <= truth[i] && truth[i] <= high;
      (simultaneous ? count->simultaneous : count->marginal)[i] += covered;
      (simultaneous ? all_simultaneous : all_marginal) &= covered;
    }
  }
  count->all_marginal += all_marginal;
  count->all_simultaneous += all_simultaneous;
}

CaseVerdict JudgeCase(const SuiteCase& c, const IdentifyOptions& base) {
  const StageLog log = GenerateLog(c.truth, c.generate);
  const IdentifyOptions options = CaseOptions(c, base);
  const ParameterSpec spec = CaseSpec(c);
  const auto t0 = std::chrono::steady_clock::now();
  const IdentifyResult fit = Identify({log}, spec, options);
  CaseVerdict v;
  v.label = c.Label();
  v.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  v.warnings = static_cast<int>(fit.diagnostics.warnings.size());
  v.chosen_initial_state = InitialStateKindName(fit.logs.front().initial_state);
  v.rmse_over_noise = fit.logs.front().rmse_m / c.generate.noise_m;
  v.rmse_over_estimated_noise = fit.diagnostics.rmse_over_noise;
  v.residual_lag1 = fit.logs.front().residual_lag1;
  v.intervals = fit.uncertainty.Reported();
  std::vector<std::string> search;
  if (fit.search_skipped) search.push_back("no search");
  if (fit.escalated > 0) search.push_back("escalated " + std::to_string(fit.escalated));
  if (fit.regridded > 0) search.push_back("regridded " + std::to_string(fit.regridded));
  if (fit.second_search) search.push_back("second search");
  for (const std::string& part : search) v.search += (v.search.empty() ? "" : ", ") + part;

  const IdentifyResult floor = FitFromTruth(c, log, options);

  const auto truth = IdentifiableValues(c.truth);
  const auto fitted = IdentifiableValues(PiezoStage::Stage(fit.values.data()));
  const auto floor_fit = IdentifiableValues(PiezoStage::Stage(floor.values.data()));
  v.right = v.right_marginal = true;
  for (int i = 0; i < kIdentifiable; ++i) {
    v.error[i] = fitted[i] / truth[i] - 1.0;
    v.floor_error[i] = floor_fit[i] / truth[i] - 1.0;
    double low = NAN, high = NAN, sim_low = NAN, sim_high = NAN, floor_low = NAN, floor_high = NAN;
    const bool has_interval = IdentifiableInterval(fit, i, false, &low, &high);
    const double half = 0.5 * (high - low);
    v.half_widths[i] = has_interval && half > 0 ? std::abs(fitted[i] - truth[i]) / half : NAN;
    const bool within = std::abs(v.error[i]) <= 0.005;
    const bool covered = has_interval && low <= truth[i] && truth[i] <= high;
    const bool covered_jointly = IdentifiableInterval(fit, i, true, &sim_low, &sim_high) &&
                                 sim_low <= truth[i] && truth[i] <= sim_high;
    // The log cannot determine the parameter to 0.5 % when the fit from the truth is further
    // off, or its own 95 % interval is wider than that (or it has none).
    const bool floor_interval = IdentifiableInterval(floor, i, false, &floor_low, &floor_high);
    const bool undeterminable = std::abs(v.floor_error[i]) > 0.005 || !floor_interval ||
                                0.5 * (floor_high - floor_low) > 0.005 * std::abs(truth[i]);
    // Coverage counts only for an interval about as narrow as the fit from the truth's: a fit
    // in a flatter region of the cost would otherwise be called right for its wider intervals.
    const bool honest_width = !floor_interval || !has_interval ||
                              half <= kMaxIntervalInflation * 0.5 * (floor_high - floor_low);
    if (!within && !(undeterminable && covered_jointly && honest_width)) {
      v.right = false;
      v.failed += (v.failed.empty() ? "" : ", ") + IdentifiableNames()[i];
    }
    if (!within && !(undeterminable && covered && honest_width)) v.right_marginal = false;
    if (!within && has_interval && v.half_widths[i] > 5) v.confidently_wrong = true;
  }
  v.rmse_ok = !v.right || v.rmse_over_noise <= 1.05;
  return v;
}

SuiteSummary Summarize(const std::vector<CaseVerdict>& verdicts) {
  SuiteSummary s;
  for (const CaseVerdict& v : verdicts) {
    ++s.cases;
    s.right += v.right;
    s.right_marginal += v.right_marginal;
    s.confidently_wrong += v.confidently_wrong;
    s.rmse_failures += !v.rmse_ok;
    s.seconds += v.seconds;
  }
  return s;
}

}  // namespace pzt::identify

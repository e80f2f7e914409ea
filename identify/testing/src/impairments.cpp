#include "pzt/identify/testing/impairments.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/identify/piezo_stage.hpp"

namespace pzt::identify {

namespace {

constexpr double kWhiteNoise_m = 1e-8;

struct Described {
  const char* name;
  const char* what;
};

// The table, in order. Noise is 10 nm white unless the text says otherwise.
const Described kImpairments[] = {
    {"white", "10 nm white noise alone (the control)"},
    {"filtered-1k", "10 nm RMS of white noise through a 2nd-order Butterworth low-pass at 1 kHz"},
    {"filtered-4k", "10 nm RMS through a 2nd-order low-pass at 4 kHz (0.8 Nyquist)"},
    {"1/f", "10 nm white + 10 nm RMS of 1/f noise (0.5 Hz - 3 kHz)"},
    {"faint-1/f", "10 nm white + 4 nm RMS of 1/f noise"},
    {"quantised", "10 nm white, the output rounded to 25 nm steps"},
    {"hum", "10 nm white + 20 nm at 50 Hz + 7 nm at 150 Hz"},
    {"spikes-huber",
     "10 nm white + spikes of 0.3-1 um on 0.5 % of the samples; --loss huber "
     "--loss-scale 3e-8"},
    {"drift", "10 nm white + a linear drift of 2 um/s; the default command"},
    {"drift-free-drift", "as drift, with --free drift"},
    {"thermal-drift", "10 nm white + 0.3 um (1 - exp(-t / 0.4 s))"},
    {"delay",
     "10 nm white, the output delayed by 1, 2 or 3 samples (by draw); the default command"},
    {"creep-0.15%",
     "10 nm white + log creep: each output step creeps by 0.15 % of itself over the "
     "log"},
    {"creep-1%", "as creep-0.15%, 1 %"},
    {"creep-5%", "as creep-0.15%, 5 %"},
    {"clipped", "10 nm white, the output clipped at 90 % of its range"},
    {"jitter",
     "10 nm white, sampling instants jittered by up to +-20 % of the interval, logged "
     "exactly"},
    {"drops", "10 nm white, 1 % of the rows dropped at random"},
    {"gap", "10 nm white, 20 consecutive rows (2 ms) missing mid-log"},
};

const Described& Find(const std::string& name) {
  for (const Described& d : kImpairments)
    if (name == d.name) return d;
  std::string valid;
  for (const Described& d : kImpairments)
    valid += (valid.empty() ? "" : ", ") + std::string(d.name);
  throw InvalidArgument("unknown impairment '" + name + "'; valid: " + valid);
}

// White noise of unit variance through a 2nd-order Butterworth low-pass (bilinear transform)
// at cutoff_Hz, scaled to rms_m over the log (a long run-in first).
std::vector<double> FilteredNoise(size_t n, double rate_Hz, double cutoff_Hz, double rms_m,
                                  std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const double k = std::tan(M_PI * cutoff_Hz / rate_Hz),
               norm = 1 / (1 + std::sqrt(2.0) * k + k * k);
  const double b0 = k * k * norm, b1 = 2 * b0, b2 = b0;
  const double a1 = 2 * (k * k - 1) * norm, a2 = (1 - std::sqrt(2.0) * k + k * k) * norm;
  std::vector<double> out(n);
  double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
  const size_t run_in = 2000;
  for (size_t i = 0; i < n + run_in; ++i) {
    const double x = normal(rng), y = b0 * x + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
    x2 = x1, x1 = x, y2 = y1, y1 = y;
    if (i >= run_in) out[i - run_in] = y;
  }
  double ss = 0;
  for (double v : out) ss += v * v;
  for (double& v : out) v *= rms_m / std::sqrt(ss / double(n));
  return out;
}

// 1/f noise: first-order low-pass components of equal variance at corners 0.5 Hz x 3^j up to
// 3 kHz (equal variance per decade is a 1/f spectrum between the corners), scaled to rms_m
// about its mean over the log.
std::vector<double> PinkNoise(size_t n, double rate_Hz, double rms_m, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> out(n, 0.0);
  for (double corner = 0.5; corner <= 3000; corner *= 3) {
    const double a = std::exp(-2 * M_PI * corner / rate_Hz), gain = std::sqrt(1 - a * a);
    double y = normal(rng);  // stationary start
    for (size_t i = 0; i < n; ++i) {
      y = a * y + gain * normal(rng);
      out[i] += y;
    }
  }
  double mean = 0;
  for (double v : out) mean += v / double(n);
  double ss = 0;
  for (double v : out) ss += (v - mean) * (v - mean);
  for (double& v : out) v = (v - mean) * rms_m / std::sqrt(ss / double(n));
  return out;
}

// Log creep of the clean output x: every change of x creeps on by `fraction` of itself over the
// log's length, logarithmically in time from 1 ms after it: x_creep(t) = fraction sum_j
// (x_j - x_{j-1}) ln(1 + (t - t_j) / 1 ms) / ln(1 + T / 1 ms).
void AddCreep(const std::vector<double>& x, double dt, double fraction, std::vector<double>* y) {
  const size_t n = x.size();
  const double tau = 1e-3, total = std::log(1 + double(n - 1) * dt / tau);
  std::vector<double> kernel(n);
  for (size_t k = 0; k < n; ++k) kernel[k] = fraction * std::log(1 + double(k) * dt / tau) / total;
  for (size_t j = 1; j < n; ++j) {
    const double step = x[j] - x[j - 1];
    if (step == 0) continue;
    for (size_t i = j; i < n; ++i) (*y)[i] += step * kernel[i - j];
  }
}

template <class Keep>
StageLog KeepRows(const StageLog& log, Keep keep) {
  StageLog out;
  out.file = log.file;
  for (size_t i = 0; i < log.size(); ++i) {
    if (!keep(i)) continue;
    out.t_s.push_back(log.t_s[i]);
    out.u_V.push_back(log.u_V[i]);
    out.y_m.push_back(log.y_m[i]);
  }
  return out;
}

}  // namespace

const std::vector<std::string>& ImpairmentNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const Described& d : kImpairments) v.push_back(d.name);
    return v;
  }();
  return names;
}

std::string DescribeImpairment(const std::string& name) { return Find(name).what; }

std::string ImpairmentCase::Label() const {
  std::ostringstream out;
  out << impairment << " #" << draw << " " << ExcitationName(base.generate.excitation);
  if (base.generate.delay_samples > 0) out << " delay=" << base.generate.delay_samples;
  return out.str();
}

ImpairmentCase MakeImpairmentCase(const std::string& impairment, int draw, uint64_t seed,
                                  const IdentifyOptions& base) {
  Find(impairment);
  ImpairmentCase c;
  c.impairment = impairment;
  c.draw = draw;
  c.seed = seed;
  // A random stage and excitation of the generated-truth suite, at rest, 10 kHz, linear
  // input, no delay or drift: the impairment is the only thing the fit is not told.
  c.base = MakeSuiteCase(draw, seed + 7777);
  GenerateOptions& g = c.base.generate;
  g.start = GeneratedStart::kRest;
  g.rate_Hz = 10000.0;
  g.hold = InputHold::kLinear;
  g.delay_samples = impairment == "delay" ? 1 + draw % 3 : 0;
  g.drift_m_per_s = 0.0;
  g.noise_m = 0.0;  // added here, with the impairment
  c.base.free_delay = c.base.free_drift = false;
  c.options = base;
  if (impairment == "spikes-huber") {
    c.options.loss = LossKind::kHuber;
    c.options.loss_scale_m = 3e-8;
  }
  if (impairment == "drift-free-drift") c.spec.Free("drift");
  return c;
}

StageLog MakeImpairedLog(const ImpairmentCase& c) {
  const std::string& name = c.impairment;
  GenerateOptions g = c.base.generate;
  std::mt19937_64 rng(c.seed * 0x2545f4914f6cdd1dull + uint64_t(c.draw) * 977 +
                      std::hash<std::string>()(name) % 1000003);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  if (name == "jitter") {
    // The truth at 10 times the rate; each row at one of the fine instants within +-20 % of
    // its nominal one.
    GenerateOptions fine = g;
    fine.rate_Hz *= 10;
    const StageLog dense = GenerateLog(c.base.truth, fine);
    StageLog log;
    log.file = dense.file;
    for (size_t i = 0; 10 * i < dense.size(); ++i) {
      const long j =
          std::clamp<long>(long(10 * i) + long(unit(rng) * 5) - 2, 0, long(dense.size()) - 1);
      if (!log.t_s.empty() && dense.t_s[j] <= log.t_s.back()) continue;
      log.t_s.push_back(dense.t_s[j]);
      log.u_V.push_back(dense.u_V[j]);
      log.y_m.push_back(dense.y_m[j] + kWhiteNoise_m * normal(rng));
    }
    return log;
  }
  StageLog log = GenerateLog(c.base.truth, g);
  const size_t n = log.size();
  const double dt = 1.0 / g.rate_Hz;
  const std::vector<double> clean = log.y_m;
  std::vector<double> noise(n);
  if (name == "filtered-1k" || name == "filtered-4k") {
    noise = FilteredNoise(n, g.rate_Hz, name == "filtered-1k" ? 1000 : 4000, kWhiteNoise_m, rng);
  } else {
    for (double& v : noise) v = kWhiteNoise_m * normal(rng);
  }
  if (name == "1/f" || name == "faint-1/f") {
    const std::vector<double> pink = PinkNoise(n, g.rate_Hz, name == "1/f" ? 1e-8 : 4e-9, rng);
    for (size_t i = 0; i < n; ++i) noise[i] += pink[i];
  }
  if (name == "hum") {
    const double p1 = 2 * M_PI * unit(rng), p3 = 2 * M_PI * unit(rng);
    for (size_t i = 0; i < n; ++i)
      noise[i] += 20e-9 * std::sin(2 * M_PI * 50 * log.t_s[i] + p1) +
                  7e-9 * std::sin(2 * M_PI * 150 * log.t_s[i] + p3);
  }
  if (name == "spikes-huber")
    for (size_t i = 0; i < n; ++i)
      if (unit(rng) < 0.005) noise[i] += (unit(rng) < 0.5 ? -1 : 1) * (0.3e-6 + 0.7e-6 * unit(rng));
  for (size_t i = 0; i < n; ++i) {
    const double t = log.t_s[i] - log.t_s[0];
    if (name == "drift" || name == "drift-free-drift") noise[i] += 2e-6 * t;
    if (name == "thermal-drift") noise[i] += 0.3e-6 * (1 - std::exp(-t / 0.4));
  }
  if (name.rfind("creep-", 0) == 0) {
    const double fraction = name == "creep-0.15%" ? 0.0015 : name == "creep-1%" ? 0.01 : 0.05;
    AddCreep(clean, dt, fraction, &noise);
  }
  for (size_t i = 0; i < n; ++i) log.y_m[i] = clean[i] + noise[i];
  if (name == "quantised")
    for (double& y : log.y_m) y = 25e-9 * std::round(y / 25e-9);
  if (name == "clipped") {
    const auto [lo, hi] = std::minmax_element(log.y_m.begin(), log.y_m.end());
    const double top = *lo + 0.9 * (*hi - *lo);
    for (double& y : log.y_m) y = std::min(y, top);
  }
  if (name == "drops") {
    std::vector<bool> keep(n);
    for (size_t i = 0; i < n; ++i) keep[i] = i == 0 || unit(rng) >= 0.01;
    return KeepRows(log, [&](size_t i) { return keep[i]; });
  }
  if (name == "gap") return KeepRows(log, [&](size_t i) { return i < n / 2 || i >= n / 2 + 20; });
  return log;
}

std::string ImpairmentVerdictName(ImpairmentVerdict v) {
  return NameOf(kImpairmentVerdictNames, v);
}

ImpairmentResult JudgeImpairment(const ImpairmentCase& c, const IdentifyResult& fit,
                                 const std::array<double, kIdentifiable>& tolerance) {
  ImpairmentResult r;
  r.label = c.Label();
  r.intervals = fit.uncertainty.Reported();
  r.warnings = static_cast<int>(fit.diagnostics.warnings.size());
  if (r.warnings > 0) r.first_warning = fit.diagnostics.warnings.front();
  for (const MisfitFinding& f : fit.misfit.findings) {
    char test[120];
    std::snprintf(test, sizeof test, "%s%s %.3g/%.3g shift %.2f", r.tests.empty() ? "" : ", ",
                  f.kind.c_str(), f.statistic, f.threshold, f.parameter_shift);
    r.tests += test;
  }
  for (const LogFit& f : fit.logs) {
    char model[80];
    std::snprintf(model, sizeof model, "; AR(%d) low-frequency ratio %.3g", f.noise_model.order(),
                  f.noise_model.low_frequency_ratio);
    r.tests += model;
    const IndependentNoise& in = f.independent_noise;
    if (in.source != "none") {
      std::snprintf(model, sizeof model, "; %s %.3g m, residual %.3g m (ratio %.3g/%.3g)",
                    in.source.c_str(), in.rms_m, in.residual_rms_m, in.ratio, in.critical_ratio);
      r.tests += model;
    }
    if (!f.spectral_lines.empty()) r.tests += "; lines " + DescribeLines(f.spectral_lines);
  }
  if (!fit.delay.note.empty()) r.tests += "; delay: " + fit.delay.note;
  const auto truth = IdentifiableValues(c.base.truth);
  const auto fitted = IdentifiableValues(PiezoStage::Stage(fit.values.data()));
  bool all_right = true, far_off = false;
  double worst = -1;
  for (int i = 0; i < kIdentifiable; ++i) {
    const double error = fitted[i] / truth[i] - 1.0;
    double low = NAN, high = NAN;
    const bool has = IdentifiableInterval(fit, i, true, &low, &high);
    const bool covered = has && low <= truth[i] && truth[i] <= high;
    const double half = has ? 0.5 * (high - low) : NAN;
    const double widths = has && half > 0 ? std::abs(fitted[i] - truth[i]) / half : NAN;
    const bool right = std::abs(error) <= tolerance[i] || covered;
    all_right = all_right && right;
    far_off = far_off || (!right && !(widths <= kFarOffHalfWidths));
    // The worst: an off parameter before a right one, then the larger error.
    const double score = (right ? 0.0 : 1e6) + std::abs(error);
    if (score > worst) {
      worst = score;
      r.worst = IdentifiableNames()[i];
      r.worst_error = error;
      r.worst_half_widths = widths;
    }
  }
  const bool alarmed = r.warnings > 0 || !r.intervals;
  r.verdict = alarmed ? (all_right ? ImpairmentVerdict::kFalseAlarm : ImpairmentVerdict::kHonest)
              : all_right ? ImpairmentVerdict::kRight
              : far_off   ? ImpairmentVerdict::kConfidentlyWrong
                          : ImpairmentVerdict::kNearMiss;
  return r;
}

std::array<double, kIdentifiable> CleanTolerance(const ImpairmentCase& c) {
  SuiteCase clean = c.base;
  clean.generate.noise_m = kWhiteNoise_m;
  const IdentifyResult floor =
      FitFromTruth(clean, GenerateLog(clean.truth, clean.generate), c.options);
  const auto truth = IdentifiableValues(c.base.truth);
  std::array<double, kIdentifiable> tolerance;
  for (int i = 0; i < kIdentifiable; ++i) {
    double low = NAN, high = NAN;
    const double half = IdentifiableInterval(floor, i, true, &low, &high) ? 0.5 * (high - low) : 0;
    tolerance[i] = std::max(kTolerance, std::isfinite(half) ? half / std::abs(truth[i]) : 0.0);
  }
  return tolerance;
}

CoverageCount MeasureImpairmentCoverage(const std::string& impairment, int draws, uint64_t seed) {
  CoverageCount count;
  for (int d = 0; d < draws; ++d) {
    const ImpairmentCase c = MakeImpairmentCase(impairment, d, seed);
    CountCoverage(FitFromTruth(c.base, MakeImpairedLog(c), c.options),
                  IdentifiableValues(c.base.truth), &count);
  }
  return count;
}

ImpairmentResult RunImpairment(const ImpairmentCase& c) {
  const StageLog log = MakeImpairedLog(c);
  const auto t0 = std::chrono::steady_clock::now();
  const IdentifyResult fit = Identify({log}, c.spec, c.options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ImpairmentResult r = JudgeImpairment(c, fit, CleanTolerance(c));
  r.seconds = seconds;
  return r;
}

}  // namespace pzt::identify

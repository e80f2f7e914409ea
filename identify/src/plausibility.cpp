#include "pzt/identify/plausibility.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

#include "pzt/core/errors.hpp"

namespace pzt::identify {

namespace {

constexpr double kMinRate_Hz = 50.0;
constexpr double kMinNatural_Hz = 1.0, kMaxNatural_Hz = 1e6;
constexpr double kMinD_m_per_V = 1e-10, kMaxD_m_per_V = 1e-3;
constexpr double kMaxDisplacement_m = 1e-2;

const char* const kTimeHint =
    "is the time column in ms or us? name it t_ms / t_us or pass --time-unit";
const char* const kOutputHint =
    "is the displacement in um or nm? name the column x_um / x_nm or pass --output-unit";

// The Bouc-Wen oscillator stands for structures, dampers and bearings: strokes up to tens of
// cm, sampled from a few Hz up.
constexpr double kOscillatorMinRate_Hz = 1.0;
constexpr double kOscillatorMaxDisplacement_m = 1.0;
const char* const kOscillatorOutputHint =
    "is the displacement in mm or um? name the column y_mm / y_um or pass --output-unit";

using Warn = std::function<void(const std::function<void(std::ostream&)>&)>;

// The rules every model shares: the sample rate and the peak displacement of every log.
void LogRules(const std::vector<StageLog>& logs, double min_rate_Hz, double max_displacement_m,
              const char* system, const char* output_hint, const Warn& warn) {
  for (const StageLog& log : logs) {
    const double dt = log.MedianInterval_s();
    if (dt > 0 && 1.0 / dt < min_rate_Hz)
      warn([&](std::ostream& w) {
        w << log.file << ": sample rate " << 1.0 / dt << " Hz (median interval " << dt
          << " s) is below " << min_rate_Hz << " Hz, implausible for " << system << "; "
          << kTimeHint;
      });
    double peak = 0.0;
    for (double y : log.y_m) peak = std::max(peak, std::abs(y));
    if (peak > max_displacement_m)
      warn([&](std::ostream& w) {
        w << log.file << ": peak displacement " << peak << " m is over " << max_displacement_m
          << " m, implausible for " << system << "; " << output_hint;
      });
  }
}

std::vector<std::string> Collect(const std::function<void(const Warn&)>& rules) {
  std::vector<std::string> warnings;
  rules([&](const std::function<void(std::ostream&)>& write) {
    std::ostringstream w;
    w.precision(3);
    write(w);
    warnings.push_back(w.str());
  });
  return warnings;
}

}  // namespace

std::vector<std::string> ImplausibleUnitWarnings(const StageParams& p,
                                                 const std::vector<StageLog>& logs) {
  return Collect([&](const Warn& warn) {
    LogRules(logs, kMinRate_Hz, kMaxDisplacement_m, "a piezo stage", kOutputHint, warn);
    const double natural_Hz = std::sqrt(p.k_N_per_m / p.m_kg) / (2 * M_PI);
    if (!(natural_Hz >= kMinNatural_Hz && natural_Hz <= kMaxNatural_Hz))
      warn([&](std::ostream& w) {
        w << "fitted natural frequency sqrt(k/m) / 2 pi = " << natural_Hz << " Hz (m = " << p.m_kg
          << " kg, k = " << p.k_N_per_m << " N/m) lies outside " << kMinNatural_Hz << " .. "
          << kMaxNatural_Hz << " Hz, implausible for a piezo stage; " << kTimeHint;
      });
    const double d = std::abs(p.d_m_per_V);
    if (!(d >= kMinD_m_per_V && d <= kMaxD_m_per_V))
      warn([&](std::ostream& w) {
        w << "fitted d = " << p.d_m_per_V << " m/V lies outside " << kMinD_m_per_V << " .. "
          << kMaxD_m_per_V << " m/V, implausible for a piezo stack; " << kOutputHint
          << " (or the voltage in mV or kV: --input-unit)";
      });
  });
}

std::vector<std::string> ImplausibleOscillatorUnitWarnings(const std::vector<StageLog>& logs) {
  return Collect([&](const Warn& warn) {
    LogRules(logs, kOscillatorMinRate_Hz, kOscillatorMaxDisplacement_m, "a Bouc-Wen oscillator",
             kOscillatorOutputHint, warn);
  });
}

void CheckInputUnits(const Model& model, const std::vector<StageLog>& logs) {
  const auto quantity = [](const std::string& unit) {
    return unit == "V" ? "a voltage" : unit == "N" ? "a force" : "an input";
  };
  for (const StageLog& log : logs)
    if (!log.input_unit.empty() && log.input_unit != model.InputUnit())
      throw InputError(log.file, 0, "",
                       "the input " + log.input_label + " is " + quantity(log.input_unit) + " [" +
                           log.input_unit + "], but model " + model.Tag() + " is driven by " +
                           quantity(model.InputUnit()) + " [" + model.InputUnit() +
                           "]; pick the model with --model (" + ModelTags() +
                           ") or, if the column's suffix is wrong, the unit with --input-unit");
}

std::vector<std::string> ImplausibleUnitWarnings(const Model& model,
                                                 const std::vector<double>& values,
                                                 const std::vector<StageLog>& logs) {
  if (values.size() != model.Parameters().size()) return {};
  return model.PlausibilityWarnings(values, logs);
}

}  // namespace pzt::identify

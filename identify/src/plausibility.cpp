#include "pzt/identify/plausibility.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pzt/identify/piezo_stage.hpp"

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

}  // namespace

std::vector<std::string> ImplausibleUnitWarnings(const StageParams& p,
                                                 const std::vector<StageLog>& logs) {
  std::vector<std::string> warnings;
  const auto warn = [&](const auto& write) {
    std::ostringstream w;
    w.precision(3);
    write(w);
    warnings.push_back(w.str());
  };
  for (const StageLog& log : logs) {
    const double dt = log.MedianInterval_s();
    if (dt > 0 && 1.0 / dt < kMinRate_Hz)
      warn([&](std::ostream& w) {
        w << log.file << ": sample rate " << 1.0 / dt << " Hz (median interval " << dt
          << " s) is below " << kMinRate_Hz << " Hz, implausible for a piezo stage; " << kTimeHint;
      });
    double peak = 0.0;
    for (double y : log.y_m) peak = std::max(peak, std::abs(y));
    if (peak > kMaxDisplacement_m)
      warn([&](std::ostream& w) {
        w << log.file << ": peak displacement " << peak << " m is over " << kMaxDisplacement_m
          << " m, implausible for a piezo stage; " << kOutputHint;
      });
  }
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
  return warnings;
}

std::vector<std::string> ImplausibleUnitWarnings(const Model& model,
                                                 const std::vector<double>& values,
                                                 const std::vector<StageLog>& logs) {
  if (!dynamic_cast<const PiezoStage*>(&model) || values.size() != model.Parameters().size())
    return {};
  return ImplausibleUnitWarnings(PiezoStage::Stage(values.data()), logs);
}

}  // namespace pzt::identify

#include "line_refit.hpp"

#include <algorithm>
#include <cmath>

#include "noise_check.hpp"
#include "pzt/identify/fitted_lines.hpp"
#include "pzt/identify/independent_noise.hpp"
#include "pzt/identify/spectral_lines.hpp"

namespace pzt::identify::detail {

IdentifyResult RefitWithLines(
    const std::vector<StageLog>& logs, IdentifyResult first,
    const std::function<IdentifyResult(const std::vector<StageLog>&)>& refit,
    std::vector<StageLog>* cleaned) {
  *cleaned = logs;
  IdentifyResult result = std::move(first);
  // The frequencies, from the first fit's residuals (lines at a periodic input's harmonics
  // are the model's error, not a disturbance: not fitted, unless at the mains' too: a 5 Hz
  // input's tenth harmonic is 50 Hz).
  std::vector<std::vector<double>> frequencies(logs.size());
  bool any = false;
  for (size_t l = 0; l < logs.size() && l < result.logs.size(); ++l) {
    const double rate_Hz = 1.0 / logs[l].MedianInterval_s();
    const double period_s = double(InputPeriod_samples(logs[l])) / rate_Hz;
    for (const SpectralLine& line :
         FindSpectralLines(FitResidual_m(result, logs[l], l), rate_Hz, period_s))
      if (!line.input_harmonic || line.mains) frequencies[l].push_back(line.frequency_Hz);
    any = any || !frequencies[l].empty();
  }
  if (!any) return result;
  std::vector<std::vector<FittedLine>> lines(logs.size());
  for (int round = 0; round <= kLineRounds; ++round) {
    // The lines on the logs less the model, under the fit's noise models; how far they moved.
    double moved = 0;
    for (size_t l = 0; l < logs.size() && l < result.logs.size(); ++l) {
      if (frequencies[l].empty()) continue;
      const size_t from = logs[l].size() - result.logs[l].fitted_samples;
      const std::vector<double> times(logs[l].t_s.begin() + long(from), logs[l].t_s.end());
      std::vector<FittedLine> fresh = FitLines(FitResidual_m(result, logs[l], l), times,
                                               frequencies[l], result.logs[l].noise_model);
      if (fresh.size() != frequencies[l].size()) continue;
      for (size_t k = 0; k < fresh.size(); ++k) {
        const double before_c = lines[l].empty() ? 0.0 : lines[l][k].cosine_m;
        const double before_s = lines[l].empty() ? 0.0 : lines[l][k].sine_m;
        moved =
            std::max(moved, std::hypot(fresh[k].cosine_m - before_c, fresh[k].sine_m - before_s) /
                                std::max(fresh[k].amplitude_std_error_m, 1e-300));
      }
      lines[l] = std::move(fresh);
      for (size_t i = 0; i < logs[l].size(); ++i)
        (*cleaned)[l].y_m[i] = logs[l].y_m[i] - LinesAt(lines[l], logs[l].t_s[i], times.front());
    }
    if ((round > 0 && moved < 0.1) || round == kLineRounds) break;
    result = refit(*cleaned);
  }
  for (size_t l = 0; l < logs.size() && l < result.logs.size(); ++l)
    result.logs[l].fitted_lines = lines[l];
  return result;
}

}  // namespace pzt::identify::detail

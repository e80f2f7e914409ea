#include "pzt/core/ringing.hpp"

#include <algorithm>
#include <cmath>

namespace pzt {

Ringing MeasureRinging(const std::vector<double>& t, const std::vector<double>& u, double from_s) {
  Ringing r;
  r.from_s = from_s;
  const size_t n = std::min(t.size(), u.size());
  size_t first = 0;
  while (first < n && t[first] < from_s) ++first;
  if (n < first + 2) return r;
  double lo = u[first], hi = u[first], sum_sq = 0.0, last_du = 0.0;
  long sign_changes = 0;
  for (size_t k = first + 1; k < n; ++k) {
    const double du = u[k] - u[k - 1], dt = t[k] - t[k - 1];
    r.total_variation_V += std::abs(du);
    if (dt > 0) sum_sq += (du / dt) * (du / dt);
    if (du != 0.0) {
      if (last_du != 0.0 && (du > 0) != (last_du > 0)) ++sign_changes;
      last_du = du;
    }
    lo = std::min(lo, u[k]);
    hi = std::max(hi, u[k]);
  }
  const double duration = t[n - 1] - t[first];
  r.du_rms_V_per_s = std::sqrt(sum_sq / static_cast<double>(n - first - 1));
  r.peak_to_peak_V = hi - lo;
  r.frequency_Hz = duration > 0 ? 0.5 * sign_changes / duration : 0.0;
  return r;
}

double ArrivalTime(const std::vector<double>& t, const std::vector<double>& x, double final_value,
                   double band) {
  const size_t n = std::min(t.size(), x.size());
  if (n == 0) return 0.0;
  const double tol = band * std::abs(final_value);
  size_t k = n;
  while (k > 0 && std::abs(x[k - 1] - final_value) <= tol) --k;
  return t[std::min(k, n - 1)];
}

}  // namespace pzt

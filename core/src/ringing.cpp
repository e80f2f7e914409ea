#include "pzt/core/ringing.hpp"

#include <algorithm>
#include <cmath>

namespace pzt {

void RingingWindow::Add(double t, double u) {
  if (samples_++ == 0) {
    first_t_ = last_t_ = t;
    last_u_ = lo_ = hi_ = u;
    return;
  }
  const double du = u - last_u_, dt = t - last_t_;
  total_variation_ += std::abs(du);
  if (dt > 0) sum_sq_ += (du / dt) * (du / dt);
  if (du != 0.0) {
    if (last_du_ != 0.0 && (du > 0) != (last_du_ > 0)) ++sign_changes_;
    last_du_ = du;
  }
  lo_ = std::min(lo_, u);
  hi_ = std::max(hi_, u);
  last_t_ = t;
  last_u_ = u;
}

Ringing RingingWindow::Result(double from_s) const {
  Ringing r;
  r.from_s = from_s;
  if (samples_ < 2) return r;
  const double duration = last_t_ - first_t_;
  r.total_variation_V = total_variation_;
  r.du_rms_V_per_s = std::sqrt(sum_sq_ / static_cast<double>(samples_ - 1));
  r.peak_to_peak_V = hi_ - lo_;
  r.frequency_Hz = duration > 0 ? 0.5 * sign_changes_ / duration : 0.0;
  return r;
}

Ringing MeasureRinging(const std::vector<double>& t, const std::vector<double>& u, double from_s) {
  const size_t n = std::min(t.size(), u.size());
  size_t first = 0;
  while (first < n && t[first] < from_s) ++first;
  RingingWindow window;
  for (size_t k = first; k < n; ++k) window.Add(t[k], u[k]);
  return window.Result(from_s);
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

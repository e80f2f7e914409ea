#include "pzt/identify/default_start.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pzt/core/errors.hpp"

namespace pzt::identify {

namespace {

struct Candidate {
  std::array<double, kPhysicalCount> values;
  double sse = std::numeric_limits<double>::infinity();
};

// Scores the candidate with d and the offset at their least-squares values (unless d is fixed), h0
// = 0.
void Score(const StageLog& log, const SampledSignal& input, const ParameterSpec& spec,
           const ModelOptions& model, Candidate* c) {
  StageParams p = StageFromPhysical(c->values, spec.n);
  const bool d_free = !spec.physical[3].HasValue();
  const double d_unit = 1e-6;  // a stage-sized response: |x| stays below the divergence limit
  if (d_free) p.d_m_per_V = d_unit;
  const size_t n = log.size();
  // Sums for y ~ g x1 + offset.
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  const bool ok = SimulateLog(p, input, 0.0, model, [&](size_t i, double x, double) {
    const double y = log.y_m[i];
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    syy += y * y;
  });
  if (!ok) return;
  const double var_x = sxx - sx * sx / n, cov = sxy - sx * sy / n, var_y = syy - sy * sy / n;
  const double g = d_free ? (var_x > 0 ? cov / var_x : 0.0) : 1.0;
  if (!(g > 0)) return;
  const double sse = var_y - 2 * g * cov + g * g * var_x;
  if (sse < c->sse) {
    c->sse = sse;
    if (d_free) c->values[3] = g * d_unit;
  }
}

}  // namespace

std::array<double, kPhysicalCount> DefaultStart(const std::vector<StageLog>& logs,
                                                const ParameterSpec& spec,
                                                const ModelOptions& model) {
  if (logs.empty()) throw InvalidArgument("DefaultStart: no logs");
  // Every k-th of the first 10000 samples of the first log, at most 2500: a start needs the
  // loop and the lag, not every sample, and the grid runs ~40 simulations. A longer window
  // would make the decimated interval too coarse for the mechanics.
  const StageLog& full = logs.front();
  const size_t window = std::min<size_t>(full.size(), 10000);
  const size_t stride = (window + 2499) / 2500;
  StageLog log;
  for (size_t i = 0; i < window; i += stride) {
    log.t_s.push_back(full.t_s[i]);
    log.u_V.push_back(full.u_V[i]);
    log.y_m.push_back(full.y_m[i]);
  }
  log.file = full.file;
  const SampledSignal input(log.t_s, log.u_V, log.file);
  const auto [u_min, u_max] = std::minmax_element(log.u_V.begin(), log.u_V.end());
  const double range_V = std::max(*u_max - *u_min, 1e-9);
  const double dt = full.MedianInterval_s();
  const double duration = log.t_s.back() - log.t_s.front();
  const auto& p = spec.physical;

  // The scale of m, b, k is whichever of them is given (fixed or a start value); k by default.
  struct Shape {
    double tau_slow, alpha, beta_plus_gamma, beta_share;
  };
  auto values_for = [&](const Shape& g, double d) {
    const double tau_fast = g.tau_slow / 20;
    const double b_over_k = g.tau_slow + tau_fast, m_over_k = g.tau_slow * tau_fast;
    double k = StageParams{}.k_N_per_m;
    if (p[2].HasValue())
      k = p[2].value;
    else if (p[0].HasValue())
      k = p[0].value / m_over_k;
    else if (p[1].HasValue())
      k = p[1].value / b_over_k;
    std::array<double, kPhysicalCount> v = {m_over_k * k,
                                            b_over_k * k,
                                            k,
                                            d,
                                            g.alpha,
                                            g.beta_plus_gamma * g.beta_share,
                                            g.beta_plus_gamma * (1 - g.beta_share)};
    for (int i = 0; i < kPhysicalCount; ++i) {
      if (p[i].HasValue()) v[i] = p[i].value;
      v[i] = std::clamp(v[i], p[i].lower, p[i].upper);
    }
    return v;
  };
  const double tau_lo = 2 * dt, tau_hi = std::max(0.05 * duration, 4 * dt);
  Shape shape{std::sqrt(tau_lo * tau_hi), 0.3, 5.0 / range_V, 0.5};
  Candidate best{values_for(shape, 1e-6)};
  Score(log, input, spec, model, &best);
  auto try_shape = [&](const Shape& g) {
    Candidate c{values_for(g, best.values[3])};
    Score(log, input, spec, model, &c);
    if (c.sse < best.sse) {
      best = c;
      shape = g;
    }
  };
  auto search_lag = [&] {
    if (p[0].HasValue() && p[1].HasValue()) return;
    const Shape base = shape;
    for (double factor : {0.5, 0.7, 1.4, 2.0}) {
      Shape g = base;
      g.tau_slow *= factor;
      try_shape(g);
    }
  };
  // Coordinate search: the lag, then the loop (alpha, saturation voltage, beta's share), then
  // the lag again for the new loop.
  const int lag_steps = 8;
  for (int i = 0; i < lag_steps; ++i)
    try_shape({tau_lo * std::pow(tau_hi / tau_lo, i / double(lag_steps - 1)), shape.alpha,
               shape.beta_plus_gamma, shape.beta_share});
  const Shape base = shape;
  for (double alpha : {0.1, 0.3, 0.6})
    for (double saturations : {2.0, 5.0, 12.0})
      for (double share : {0.25, 0.5, 0.75})
        try_shape({base.tau_slow, alpha, saturations / range_V, share});
  search_lag();
  if (!std::isfinite(best.sse))
    throw InvalidArgument(log.file + ": no default start simulates this log; give start values");
  return best.values;
}

}  // namespace pzt::identify

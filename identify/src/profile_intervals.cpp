#include "pzt/identify/profile_intervals.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "pzt/core/errors.hpp"

namespace pzt::identify {

void ProfileOptions::Validate() const {
  if (!(tolerance > 0)) ThrowViolation("ProfileOptions::tolerance", tolerance, "> 0");
  if (!(min_relative_half_width >= 0))
    ThrowViolation("ProfileOptions::min_relative_half_width", min_relative_half_width, ">= 0");
  if (max_refits < 1) ThrowViolation("ProfileOptions::max_refits", max_refits, ">= 1");
  if (!(max_std_errors > 3))
    ThrowViolation("ProfileOptions::max_std_errors", max_std_errors, "> 3");
}

namespace {

// One side of one coordinate: sqrt(delta chi^2) of the held refits at t standard errors out
// (solver coordinates), kept so that the second level starts from the first's bracket.
class ProfileSide {
 public:
  ProfileSide(const ProfileCallbacks& callbacks, int i, const std::string& name, double side,
              const std::vector<double>& x_hat, const std::vector<double>& path, double cost_hat,
              double variance, ProfileReport* report)
      : callbacks_(callbacks),
        i_(i),
        name_(name),
        side_(side),
        x_hat_(x_hat),
        path_(path),
        cost_hat_(cost_hat),
        variance_(variance),
        report_(report) {
    samples_[0.0] = 0.0;
  }

  // The point t standard errors out along the Jacobian's profile path.
  std::vector<double> PathPoint(double t) const {
    std::vector<double> x = x_hat_;
    for (size_t j = 0; j < x.size(); ++j) x[j] += side_ * t * path_[j];
    return x;
  }
  // sqrt(2 delta cost / variance) at x: 0 below the fit's cost.
  double Chi(double cost) const {
    return std::sqrt(std::max(0.0, 2.0 * (cost - cost_hat_) / variance_));
  }

  // t where the profile reaches z, by refits; +inf when it stays below z out to max_t, or
  // stops rising before the refits run out.
  double End(double z, double max_t, int max_refits) {
    for (int refit = 0; refit < max_refits; ++refit) {
      if (const double t = NearEnd(z); !std::isnan(t)) return t;
      const auto above = FirstAtOrAbove(z);
      const auto below = std::prev(above);
      double t;
      if (above == samples_.end()) {
        if (below->first >= max_t) return INFINITY;
        t = Extrapolate(z, max_t);
      } else if (!std::isfinite(above->second)) {
        // A wall (a bound, or a point the model cannot evaluate): the end lies before it.
        t = 0.5 * (below->first + above->first);
      } else {
        t = Interpolate(z);
      }
      Evaluate(t);
    }
    if (const double t = NearEnd(z); !std::isnan(t)) return t;
    if (FirstAtOrAbove(z) != samples_.end()) return Interpolate(z);
    // Out of refits below z: the secant, if chi still rises.
    const double t = Secant(z);
    return t < max_t ? t : INFINITY;
  }
  // Beyond the samples, all below z: the secant of the last two (chi grows linearly in t for a
  // quadratic cost), at most 4 times further out and at most max_t.
  double Extrapolate(double z, double max_t) const {
    const double last = samples_.rbegin()->first;
    if (last == 0.0) return z;
    return std::min({Secant(z), 4.0 * last, max_t});
  }
  // t where chi reaches z, linear between the samples so far; +inf if none reached it.
  double Interpolate(double z) const {
    const auto above = FirstAtOrAbove(z);
    if (above == samples_.end()) return INFINITY;
    const auto below = std::prev(above);
    if (!std::isfinite(above->second))  // a wall: the end lies between, at most at the wall
      return above->first;
    return below->first +
           (z - below->second) / (above->second - below->second) * (above->first - below->first);
  }

 private:
  static constexpr double kChiTolerance = 0.03;  // of z: a refit this close is the end
  // The t of a refit within kChiTolerance of z, NaN if none.
  double NearEnd(double z) const {
    for (const auto& [t, chi] : samples_)
      if (t > 0 && std::abs(chi - z) <= kChiTolerance * z) return t;
    return std::nan("");
  }
  // Where the line through the last two samples reaches z; +inf unless chi rises between them.
  double Secant(double z) const {
    const auto last = std::prev(samples_.end());
    const auto before = std::prev(last);
    const double slope = (last->second - before->second) / (last->first - before->first);
    return slope > 0 ? last->first + (z - last->second) / slope : INFINITY;
  }
  std::map<double, double>::const_iterator FirstAtOrAbove(double z) const {
    return std::find_if(samples_.begin(), samples_.end(),
                        [&](const auto& s) { return s.second >= z; });
  }
  void Evaluate(double t) {
    double cost = callbacks_.held_cost(i_, PathPoint(t));
    ++report_->refits;
    if (!std::isfinite(cost)) {
      // The path's other coordinates may leave what the model can simulate (a delay or a pole
      // moved with the held parameter) where holding it alone does not: the refit then starts
      // from the fit's values with only the held coordinate moved.
      std::vector<double> x = x_hat_;
      x[i_] = PathPoint(t)[i_];
      cost = callbacks_.held_cost(i_, x);
      ++report_->refits;
    }
    // Lower by more than half a residual variance (delta chi^2 > 1), not solver tolerance.
    if (cost < cost_hat_ - 0.5 * variance_ && cost < report_->lower_cost) {
      report_->lower_cost = cost;
      report_->lower_cost_along = name_;
    }
    // A point the model cannot evaluate bounds the parameter there (a wall of the model).
    samples_[t] = std::isfinite(cost) ? Chi(cost) : INFINITY;
  }

  const ProfileCallbacks& callbacks_;
  int i_;
  const std::string& name_;
  double side_;
  const std::vector<double>& x_hat_;
  const std::vector<double>& path_;
  double cost_hat_, variance_;
  ProfileReport* report_;
  std::map<double, double> samples_;  // t -> sqrt(delta chi^2), increasing in t
};

// The physical value of coordinate f displaced by dx in solver coordinates.
double Physical(const FreeCoordinate& f, double dx) {
  if (f.logarithmic) return f.value * std::exp(dx);
  return f.value + dx * f.unit_factor;
}

}  // namespace

ProfileReport ProfileIntervals(const ProfileCallbacks& callbacks,
                               const std::vector<FreeCoordinate>& free,
                               const double* physical_block,
                               const std::vector<Combination>& combinations,
                               const std::vector<double>& x_hat, double cost_hat, Uncertainty* u,
                               const ProfileOptions& options) {
  options.Validate();
  ProfileReport report;
  report.lower_cost = cost_hat;
  if (!u->available || u->solver_covariance.rows() != static_cast<long>(free.size())) return report;
  const double variance = u->residual_variance;
  const double z_sim = u->simultaneous_z;
  if (!(variance > 0) || !std::isfinite(z_sim)) return report;
  if (!(options.max_std_errors > z_sim))
    ThrowViolation("ProfileOptions::max_std_errors", options.max_std_errors,
                   "> the simultaneous z, " + std::to_string(z_sim));
  for (size_t i = 0; i < free.size(); ++i) {
    if (free[i].block != physical_block) continue;
    const double sigma = std::sqrt(std::max(u->solver_covariance(i, i), 0.0));
    if (!(sigma > 0)) continue;
    const double relative_half_width =
        free[i].logarithmic ? z_sim * sigma
                            : z_sim * sigma * free[i].unit_factor / std::abs(free[i].value);
    if (!(relative_half_width >= options.min_relative_half_width)) continue;
    // Per standard error of coordinate i, the others' regression on it.
    std::vector<double> path(free.size());
    for (size_t j = 0; j < free.size(); ++j) path[j] = u->solver_covariance(j, i) / sigma;
    bool profiled = false;
    for (const double side : {-1.0, 1.0}) {
      ProfileSide profile(callbacks, static_cast<int>(i), free[i].name, side, x_hat, path, cost_hat,
                          variance, &report);
      const double quadratic = profile.Chi(callbacks.cost(profile.PathPoint(z_sim)));

      if (std::abs(quadratic / z_sim - 1.0) <= options.tolerance) continue;
      const double max_t = options.max_std_errors;
      double t_sim = profile.End(z_sim, max_t, options.max_refits);
      // The marginal end from the same refits (z_sim >= 1.96, so it lies no further out).
      double t_marginal = profile.Interpolate(1.96);
      if (!std::isfinite(t_marginal) && std::isfinite(t_sim))
        t_marginal = profile.Extrapolate(1.96, max_t);
      t_marginal = std::min(t_marginal, t_sim);
      // The profile only widens: a held refit that stops short of its minimum (its iteration
      // limit, a start the model cannot simulate) overstates the profile and would pull the end
      // in, down to the estimate itself (seen on noise draws of suite seed 2's case 36), so an
      // end inside the Jacobian's (t = z on the path) keeps the Jacobian's.
      if (!(t_sim > z_sim || t_marginal > 1.96)) continue;  // the Jacobian's ends stand
      profiled = true;
      t_sim = std::max(t_sim, z_sim);
      t_marginal = std::max(t_marginal, 1.96);
      auto end = [&](double t) {
        if (!std::isfinite(t)) {
          if (std::find(report.unbounded.begin(), report.unbounded.end(), free[i].name) ==
              report.unbounded.end())
            report.unbounded.push_back(free[i].name);
          return free[i].logarithmic && side < 0 ? 0.0 : side * double(INFINITY);
        }
        return Physical(free[i], side * t * sigma);
      };
      (side < 0 ? u->ci_low : u->ci_high)[i] = end(t_marginal);
      (side < 0 ? u->simultaneous_low : u->simultaneous_high)[i] = end(t_sim);
    }
    if (!profiled) continue;
    u->profiled[i] = true;
    report.profiled.push_back(free[i].name);
    // Combinations of this parameter alone (the others fixed) follow its ends.
    for (Uncertainty::CombinationValue& c : u->combinations) {
      const Combination* spec = nullptr;
      for (const Combination& m : combinations)
        if (m.name == c.name) spec = &m;
      if (!spec) continue;
      double power = 0.0;
      int free_in = 0;
      for (const auto& [name, p] : spec->powers)
        for (const FreeCoordinate& f : free)
          if (f.block == physical_block && f.name == name) {
            ++free_in;
            if (name == free[i].name) power = p;
          }
      if (free_in != 1 || power == 0.0) continue;
      auto mapped = [&](double end) { return c.value * std::pow(end / free[i].value, power); };
      double lo = mapped(u->ci_low[i]), hi = mapped(u->ci_high[i]);
      double sim_lo = mapped(u->simultaneous_low[i]), sim_hi = mapped(u->simultaneous_high[i]);
      if (power < 0) {
        std::swap(lo, hi);
        std::swap(sim_lo, sim_hi);
      }
      c.ci_low = lo;
      c.ci_high = hi;
      c.simultaneous_low = sim_lo;
      c.simultaneous_high = sim_hi;
    }
  }
  return report;
}

}  // namespace pzt::identify

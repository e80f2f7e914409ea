#pragma once
// Profile-likelihood interval ends where the Jacobian's quadratic picture of the cost fails.
//
// The Jacobian's intervals assume the cost is quadratic out to their ends. Along a poorly
// determined, nonlinear direction (m/k of a slow log, read through a delay and a drift) it is
// not, and a 95 % interval from the Jacobian can miss the truth by several standard errors.
// The profile likelihood does not assume it: an end is where the cost, minimised over the other
// free coordinates with this one held, has risen by z^2 / 2 residual variances.
//
// Profiling needs refits, so it runs only where it may change the answer. A family parameter
// whose simultaneous interval is wider than min_relative_half_width of its value has each
// quadratic end checked first, with one cost evaluation, along the Jacobian's profile path (the
// other coordinates moved by their regression on this one): where sqrt(delta chi^2) there is
// within `tolerance` of z, the Jacobian's end stands. Otherwise the simultaneous end on that
// side is found by refits with the coordinate held, and the marginal one (z = 1.96)
// interpolated between them. The path check is cheap but often fails in the curved valleys of
// the Bouc-Wen cost where the profile itself is quadratic; then the first refit, at the
// Jacobian's end, confirms it. The path's cost is at least the profile's, so a passed check
// cannot show that the profile end lies further out; it shows the cost is quadratic there.
// A held refit stops at its iteration limit: its cost is then above the profile's, and the end
// it gives is on the narrow side. So the profile only widens an interval: an end it finds
// inside the Jacobian's keeps the Jacobian's.

#include <functional>
#include <string>
#include <vector>

#include "pzt/identify/uncertainty.hpp"

namespace pzt::identify {

struct ProfileOptions {
  double tolerance = 0.1;  // of sqrt(delta chi^2) / z at the quadratic end; > 0
  // A parameter determined better than this (simultaneous half-width over value) is not
  // checked: over so short a range its profile is close to quadratic (suite seed 2's case 14:
  // the parameters at 0.02-0.8 % had profile ends within 5 % of z of the Jacobian's). >= 0.
  double min_relative_half_width = 0.01;
  int max_refits = 4;  // per end; >= 1
  // An end further than this many standard errors (solver coordinates) is unbounded: the
  // logs do not bound the parameter on that side. > 3 and > the simultaneous z.
  double max_std_errors = 30.0;
  void Validate() const;
};

struct ProfileCallbacks {
  // The cost at x (every free coordinate of Uncertainty::names, in solver coordinates); +inf
  // where the model cannot be evaluated.
  std::function<double(const std::vector<double>& x)> cost;
  // The least cost with coordinate i held at x[i] and the others refitted from x; +inf when no
  // usable fit results.
  std::function<double(int i, const std::vector<double>& x)> held_cost;
};

struct ProfileReport {
  std::vector<std::string> profiled;   // parameters whose ends are the profile's
  std::vector<std::string> unbounded;  // ... of which an end is unbounded
  int refits = 0;
  // A held refit that reached a lower cost than the fit: the fit is not the least-cost one
  // (another basin lies along that parameter). Names the parameter; empty if none.
  std::string lower_cost_along;
  double lower_cost = 0.0;
};

// Updates u's intervals (marginal 1.96 and simultaneous u->simultaneous_z) of the free
// coordinates in the family (free[i].block == physical_block) whose quadratic ends fail the
// check, and marks them in u->profiled; u's combinations (as the model's `combinations`
// define them) with exactly one free parameter follow it. x_hat: the fit in solver coordinates,
// cost_hat its cost. u must be available.
ProfileReport ProfileIntervals(const ProfileCallbacks& callbacks,
                               const std::vector<FreeCoordinate>& free,
                               const double* physical_block,
                               const std::vector<Combination>& combinations,
                               const std::vector<double>& x_hat, double cost_hat, Uncertainty* u,
                               const ProfileOptions& options = {});

}  // namespace pzt::identify

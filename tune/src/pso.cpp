#include "pzt/tune/pso.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common.hpp"
#include "pzt/core/errors.hpp"

namespace pzt::tune {

void PsoOptions::Validate() const {
  if (swarm_size < 1) ThrowViolation("PsoOptions::swarm_size", swarm_size, ">= 1");
  if (iterations < 1) ThrowViolation("PsoOptions::iterations", iterations, ">= 1");
  if (!(inertia_start >= 0 && inertia_start < 2))
    ThrowViolation("PsoOptions::inertia_start", inertia_start, "0 <= inertia_start < 2");
  if (!(inertia_end >= 0 && inertia_end < 2))
    ThrowViolation("PsoOptions::inertia_end", inertia_end, "0 <= inertia_end < 2");
  if (!(c1 >= 0 && std::isfinite(c1))) ThrowViolation("PsoOptions::c1", c1, ">= 0, finite");
  if (!(c2 >= 0 && std::isfinite(c2))) ThrowViolation("PsoOptions::c2", c2, ">= 0, finite");
  if (!(c1 + c2 > 0)) ThrowViolation("PsoOptions::c1 + c2", c1 + c2, "> 0");
  if (!(velocity_clamp > 0))
    ThrowViolation("PsoOptions::velocity_clamp", velocity_clamp, "> 0 (infinity for none)");
  if (bound_handling != "clamp" && bound_handling != "reflect" && bound_handling != "random")
    ThrowViolation("PsoOptions::bound_handling", bound_handling, "clamp, reflect or random");
  if (initialization != "uniform" && initialization != "thesis")
    ThrowViolation("PsoOptions::initialization", initialization, "uniform or thesis");
  for (double s : thesis_scale)
    if (!(s > 0 && std::isfinite(s))) ThrowViolation("PsoOptions::thesis_scale", s, "> 0");
}

PsoOptions ThesisPsoOptions() {
  PsoOptions o;
  o.swarm_size = 4;
  o.iterations = 20;
  o.initialization = "thesis";
  return o;
}

TunerOutcome Pso::Run(Objective& objective, const TuneOptions& options,
                      std::mt19937_64& rng) const {
  (void)options;
  const PsoOptions& o = options_;
  const Bounds& b = objective.bounds();
  const size_t n = b.size();
  const size_t particles = static_cast<size_t>(o.swarm_size);
  std::vector<double> x, v(particles * n, 0.0), vmax(n);
  for (size_t i = 0; i < n; ++i) vmax[i] = o.velocity_clamp * (b.upper[i] - b.lower[i]);
  for (size_t p = 0; p < particles; ++p) {
    if (o.initialization == "thesis") {
      for (size_t i = 0; i < n; ++i) {
        const double scale = o.thesis_scale[std::min(i, o.thesis_scale.size() - 1)];
        x.push_back(std::clamp(scale * detail::Uniform01(rng), b.lower[i], b.upper[i]));
      }
    } else {
      detail::AppendUniform(b, rng, &x);
    }
  }
  std::vector<double> fx = objective.Batch(x);
  std::vector<double> pbest = x, fp = fx, gbest;
  double fg = std::numeric_limits<double>::infinity();
  auto update_global = [&] {
    for (size_t p = 0; p < particles; ++p)
      if (fp[p] < fg) {
        fg = fp[p];
        gbest.assign(pbest.begin() + p * n, pbest.begin() + (p + 1) * n);
      }
  };
  update_global();
  for (int k = 1; k < o.iterations && !objective.CheckStop(); ++k) {
    const double progress = o.iterations > 2 ? double(k - 1) / double(o.iterations - 2) : 0.0;
    const double w = o.inertia_start + (o.inertia_end - o.inertia_start) * progress;
    for (size_t p = 0; p < particles; ++p) {
      for (size_t i = 0; i < n; ++i) {
        const size_t j = p * n + i;
        const double r1 = detail::Uniform01(rng), r2 = detail::Uniform01(rng);
        double vel = w * v[j] + o.c1 * r1 * (pbest[j] - x[j]) + o.c2 * r2 * (gbest[i] - x[j]);
        vel = std::clamp(vel, -vmax[i], vmax[i]);
        double pos = x[j] + vel;
        if (pos < b.lower[i] || pos > b.upper[i]) {
          if (o.bound_handling == "reflect") {
            const double edge = pos < b.lower[i] ? b.lower[i] : b.upper[i];
            pos = std::clamp(2 * edge - pos, b.lower[i], b.upper[i]);
            vel = -vel;
          } else if (o.bound_handling == "random") {
            pos = std::uniform_real_distribution<double>(b.lower[i], b.upper[i])(rng);
          } else {
            pos = std::clamp(pos, b.lower[i], b.upper[i]);
            vel = 0.0;
          }
        }
        v[j] = vel;
        x[j] = pos;
      }
    }
    // A particle's new value only matters if it is below its personal best (fx < fp below),
    // so its evaluation may stop once past it (TuneOptions::early_abandonment).
    fx = objective.Batch(x, &fp);
    for (size_t p = 0; p < particles; ++p)
      if (fx[p] < fp[p]) {
        fp[p] = fx[p];
        std::copy(x.begin() + p * n, x.begin() + (p + 1) * n, pbest.begin() + p * n);
      }
    update_global();
  }
  return {Termination::kIterations, 0, "swarm iterations completed"};
}

TunerInfo PsoInfo() {
  TunerInfo info;
  info.name = "pso";
  info.summary = "particle swarm, the thesis variant (global best, inertia 0.9 -> 0.4)";
  info.budget_rule =
      "iterations = ceil(budget / swarm_size) unless given, so the budget ends the run "
      "part-way through the last iteration; no convergence test (a given, shorter "
      "iterations ends it as 'iterations')";
  info.conformance = {{"pso"}};
  info.make = OptionsFactory<Pso, PsoOptions>("pso", [](Parameters& p, long budget, PsoOptions* o) {
    bool thesis = false;
    p.Read("thesis", &thesis);
    if (thesis) *o = ThesisPsoOptions();
    p.Read("swarm_size", &o->swarm_size);
    // The initial swarm counts as the first iteration.
    if (budget > 0 && !p.Has("iterations") && o->swarm_size >= 1)
      o->iterations = 1 + RoundsForBudget(budget, o->swarm_size, o->swarm_size);
    p.Read("iterations", &o->iterations, "inertia_start", &o->inertia_start, "inertia_end",
           &o->inertia_end, "c1", &o->c1, "c2", &o->c2, "velocity_clamp", &o->velocity_clamp,
           "bound_handling", &o->bound_handling, "initialization", &o->initialization);
  });
  return info;
}

}  // namespace pzt::tune

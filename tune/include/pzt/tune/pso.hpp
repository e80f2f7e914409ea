#pragma once
// Particle swarm optimisation, the variant of the thesis (Minjal 2013, section 5.3.2):
// global-best topology, inertia falling linearly from inertia_start to inertia_end over the
// iterations, c1 = c2 = 1.4,
//   v <- w v + c1 r1 (p_best - x) + c2 r2 (g_best - x),   x <- x + v
// with r1, r2 ~ U(0, 1) per component, and the global best updated after each iteration
// (synchronous), which is what lets a swarm be evaluated as one batch on several threads.
//
// Hand-written rather than taken from pagmo2 or a PSO library: the thesis' exact variant
// (its inertia schedule, its initialisation, its evaluation count swarm x iterations) has to
// be replayed; the loop is ~60 lines; and a library would bypass our Objective wrapper's
// counting, batching and determinism guarantees.

#include <string>
#include <vector>

#include "pzt/tune/tuner.hpp"

namespace pzt::tune {

struct PsoOptions {
  int swarm_size = 20;  // particles; the thesis uses 4
  // Iterations including the evaluation of the initial swarm: swarm_size x iterations
  // evaluations in all (the thesis: 4 x 20 = 80).
  int iterations = 50;
  double inertia_start = 0.9;  // w at the first velocity update [-]
  double inertia_end = 0.4;    // w at the last one [-]
  double c1 = 1.4;             // cognitive coefficient [-]
  double c2 = 1.4;             // social coefficient [-]
  // Largest |v_i| as a fraction of (upper_i - lower_i); > 0, may be infinity (no clamp).
  double velocity_clamp = 0.2;
  // At a bound: "clamp" (stop there, zero that velocity component), "reflect" (mirror the
  // position and reverse the velocity) or "random" (redraw the component in the box).
  std::string bound_handling = "clamp";
  // "uniform": positions uniform in the bounds. "thesis": x_i ~ U(0, thesis_scale_i)
  // (Kp, Ki ~ U(0, 1), Kd ~ U(0, 0.01)), clamped into the bounds, to replay the thesis.
  std::string initialization = "uniform";
  std::vector<double> thesis_scale = {1.0, 1.0, 0.01};
  void Validate() const;
};

// The thesis' settings: 4 particles, 20 iterations, its initialisation.
PsoOptions ThesisPsoOptions();

class Pso : public TunerWith<PsoOptions> {
 public:
  explicit Pso(PsoOptions options = {}) : TunerWith(std::move(options), "pso", true) {}
  TunerOutcome Run(Objective& objective, const TuneOptions& options,
                   std::mt19937_64& rng) const override;
};

}  // namespace pzt::tune

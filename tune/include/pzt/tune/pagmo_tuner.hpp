#pragma once
// pagmo2's single-objective algorithms by name ("pagmo:cmaes", "pagmo:xnes", "pagmo:sade",
// "pagmo:de1220", "pagmo:pso_gen", "pagmo:sga", "pagmo:bee_colony", "pagmo:gwo",
// "pagmo:simulated_annealing"): CMA-ES and xNES are the black-box community's references,
// which neither NLopt nor our own tuners provide. Every fitness call goes through the
// Objective wrapper (counted, guarded, recorded like every other tuner's); where pagmo has
// batch evaluation (pso_gen), its bfe is the wrapper's Batch, so the swarm is evaluated on
// --threads threads with results independent of the count. The algorithm's and the
// population's seeds are drawn from the run's generator.
//
// Budget: generations = 0 (the default) sizes the algorithm's generation count to the
// wrapper's budget at the start of the run (population + generations x evaluations per
// generation >= budget), so the budget ends the run; pagmo's own stop tests (ftol / xtol of
// cmaes, xnes, sade, de1220) may end it earlier, reported as "converged".

#include <string>
#include <vector>

#include "pzt/tune/tuner.hpp"

namespace pzt::tune {

struct PagmoOptions {
  std::string algorithm = "cmaes";  // one of PagmoAlgorithmNames()
  int population = 0;               // individuals; 0 = the algorithm's usual size for the dimension
  int generations = 0;              // 0 = as many as the budget allows
  double sigma0 = 0.5;              // cmaes, xnes: initial step as a fraction of the box width
  // cmaes, xnes, sade, de1220: stop when the population's spread in f (ftol) or in x (xtol)
  // falls below; 0 = off, so that only the budget ends the run.
  double ftol = 1e-6, xtol = 1e-6;
  int variant = 0;  // sade: DE variant 1..18, pso_gen: 1..6; 0 = pagmo's default (2, 5)
  int limit = 20;   // bee_colony: trials before a food source is abandoned
  double start_temperature = 10.0, final_temperature = 0.1;  // simulated_annealing
  void Validate() const;
};

std::vector<std::string> PagmoAlgorithmNames();

class PagmoTuner : public TunerWith<PagmoOptions> {
 public:
  explicit PagmoTuner(const PagmoOptions& options)
      : TunerWith(options, "pagmo:" + options.algorithm, true) {}
  TunerOutcome Run(Objective& objective, const TuneOptions& options,
                   std::mt19937_64& rng) const override;
};

}  // namespace pzt::tune

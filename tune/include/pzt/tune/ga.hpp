#pragma once
// Real-coded genetic algorithm with the operators of Deb's NSGA-II reduced to one objective:
// binary tournament selection, simulated binary crossover (SBX, Deb & Agrawal 1995, the
// bounded form of Deb & Beyer 2001) or BLX-alpha (Eshelman & Schaffer 1993), polynomial
// mutation (Deb & Goyal 1996) or Gaussian mutation, and elitism: the elite_count best of the
// parents pass unchanged into each new generation.
//
// Hand-written for the same reasons as PSO (pso.hpp): the operators are short, and every
// evaluation has to go through our Objective wrapper in batches for deterministic threading.

#include <string>

#include "pzt/tune/tuner.hpp"

namespace pzt::tune {

struct GaOptions {
  int population = 40;
  // Generations including the initial population: population x generations evaluations,
  // minus the elite re-used from one generation to the next.
  int generations = 50;
  int tournament_size = 2;
  std::string crossover = "sbx";  // "sbx" or "blx"
  double crossover_probability = 0.9;
  double sbx_eta = 15.0;                // SBX distribution index; larger = children nearer parents
  double blx_alpha = 0.5;               // BLX-alpha extension of the parents' interval [-]
  std::string mutation = "polynomial";  // "polynomial" or "gaussian"
  // Per-gene mutation probability; 0 = 1 / dimension.
  double mutation_probability = 0.0;
  double polynomial_eta = 20.0;  // polynomial mutation distribution index
  double gaussian_sigma = 0.1;   // Gaussian mutation sigma, fraction of (upper - lower)
  int elite_count = 2;
  void Validate() const;
};

class Ga : public TunerWith<GaOptions> {
 public:
  explicit Ga(GaOptions options = {}) : TunerWith(std::move(options), "ga", true) {}
  TunerOutcome Run(Objective& objective, const TuneOptions& options,
                   std::mt19937_64& rng) const override;
};

}  // namespace pzt::tune

#pragma once
// Any NLopt algorithm by name ("nlopt:LN_BOBYQA", "nlopt:GN_DIRECT_L", ...) through NLopt's C
// API, on the box scaled to the unit cube. The callback runs every evaluation through the Objective
// wrapper; an exception inside it is stored, the solve is stopped with nlopt_force_stop, and the
// exception is rethrown after nlopt_optimize returns. The problem is given in its penalised form
// (constraints folded into the value), which every NLopt algorithm accepts.

#include <string>
#include <vector>

#include "pzt/tune/tuner.hpp"

namespace pzt::tune {

struct NloptOptions {
  std::string algorithm = "LN_BOBYQA";  // NLopt's name without the NLOPT_ prefix
  // NLopt sees the box as the unit cube (the gains differ by four orders of magnitude): stop
  // when every scaled coordinate z_i moves less than xtol_rel |z_i|; 0 = off. Negative =
  // automatic: 1e-8 for local algorithms, off for global ones, whose tolerance tests fire
  // while the population is still in a valley (CRS2 on Rosenbrock), so the budget ends them.
  double xtol_rel = -1.0;
  double ftol_rel = -1.0;  // stop when f changes by less than ftol_rel |f|; as xtol_rel: 1e-12
  // Algorithm for the local searches of AUGLAG and MLSL.
  std::string local_algorithm = "LN_BOBYQA";
  int population = 0;  // CRS2, ISRES, ESCH, MLSL population; 0 = NLopt's default
  // Initial step of local derivative-free algorithms as a fraction of (upper - lower);
  // 0 = NLopt's own choice.
  double initial_step = 0.0;
  void Validate() const;
};

// Every algorithm name NLopt knows ("GN_DIRECT", ..., without the NLOPT_ prefix).
std::vector<std::string> NloptAlgorithmNames();

// GN_, GD_ and the G_MLSL meta-algorithms search the box; LN_, LD_ and AUGLAG are local.
class NloptTuner : public TunerWith<NloptOptions> {
 public:
  explicit NloptTuner(const NloptOptions& options)
      : TunerWith(options, "nlopt:" + options.algorithm,
                  !options.algorithm.empty() && options.algorithm[0] == 'G') {}
  TunerOutcome Run(Objective& objective, const TuneOptions& options,
                   std::mt19937_64& rng) const override;
};

}  // namespace pzt::tune

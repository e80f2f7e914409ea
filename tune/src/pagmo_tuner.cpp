#include "pzt/tune/pagmo_tuner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/bee_colony.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/de1220.hpp>
#include <pagmo/algorithms/gwo.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/algorithms/simulated_annealing.hpp>
#include <pagmo/algorithms/xnes.hpp>
#include <pagmo/batch_evaluators/member_bfe.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include "pzt/core/errors.hpp"
#include "pzt/core/named_values.hpp"

namespace pzt::tune {

namespace {

// pagmo's user-defined problem: every call goes to the wrapper. Once the wrapper has stopped
// (budget, time, target), StopRequested unwinds out of pagmo's evolve; Minimize catches it.
struct WrappedProblem {
  Objective* objective = nullptr;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    return {objective->Value(x)};
  }
  pagmo::vector_double batch_fitness(const pagmo::vector_double& flat) const {
    pagmo::vector_double values = objective->Batch(flat);
    if (objective->stopped()) throw StopRequested{};
    return values;
  }
  bool has_batch_fitness() const { return true; }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {objective->bounds().lower, objective->bounds().upper};
  }
  // The wrapper is not re-entrant from pagmo's own thread pools; ours does the threading.
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::none; }
  std::string get_name() const { return objective->problem().name(); }
};

struct AlgorithmSpec {
  std::string name;
  // Usual population for dimension n, the smallest pagmo accepts, evaluations per generation.
  int (*population)(int n);
  int min_population;
  int (*per_generation)(int population, int n);
  bool batch;  // has a bfe
};

int ByDimension(int n) { return 4 + static_cast<int>(std::floor(3.0 * std::log(n))); }
int Twenty(int) { return 20; }
int One(int) { return 1; }
int Whole(int population, int) { return population; }
int Twice(int population, int) { return 2 * population; }
// Simulated annealing: bin_size (20) x dimension evaluations per range adjustment.
int AnnealingStep(int, int n) { return 20 * n; }

const std::vector<AlgorithmSpec>& Specs() {
  static const std::vector<AlgorithmSpec> specs = {
      {"cmaes", ByDimension, 5, Whole, false},
      {"xnes", ByDimension, 4, Whole, false},
      {"sade", Twenty, 7, Whole, false},
      {"de1220", Twenty, 7, Whole, false},
      {"pso_gen", Twenty, 2, Whole, true},
      {"sga", Twenty, 2, Whole, false},
      {"bee_colony", Twenty, 2, Twice, false},
      {"gwo", Twenty, 3, Whole, false},
      {"simulated_annealing", One, 1, AnnealingStep, false},
  };
  return specs;
}

const AlgorithmSpec& Spec(const std::string& name) {
  for (const auto& s : Specs())
    if (s.name == name) return s;
  throw InvalidArgument("PagmoOptions::algorithm = '" + name +
                        "' is not supported; valid: " + JoinNames(PagmoAlgorithmNames()));
}

pagmo::algorithm MakeAlgorithm(const PagmoOptions& o, unsigned generations, unsigned seed) {
  const std::string& a = o.algorithm;
  const auto variant = [&](unsigned fallback) {
    return o.variant > 0 ? static_cast<unsigned>(o.variant) : fallback;
  };
  if (a == "cmaes")
    return pagmo::algorithm{
        pagmo::cmaes(generations, -1, -1, -1, -1, o.sigma0, o.ftol, o.xtol, false, true, seed)};
  if (a == "xnes")
    return pagmo::algorithm{
        pagmo::xnes(generations, -1, -1, -1, o.sigma0, o.ftol, o.xtol, false, true, seed)};
  if (a == "sade")
    return pagmo::algorithm{pagmo::sade(generations, variant(2), 1, o.ftol, o.xtol, false, seed)};
  if (a == "de1220")
    return pagmo::algorithm{pagmo::de1220(generations,
                                          pagmo::de1220_statics<void>::allowed_variants, 1, o.ftol,
                                          o.xtol, false, seed)};
  if (a == "pso_gen") {
    pagmo::pso_gen pso(generations, 0.7298, 2.05, 2.05, 0.5, variant(5), 2, 4, false, seed);
    pso.set_bfe(pagmo::bfe{pagmo::member_bfe{}});
    return pagmo::algorithm{pso};
  }
  if (a == "sga")
    return pagmo::algorithm{pagmo::sga(generations, .90, 1., 0.02, 1., 2, "exponential",
                                       "polynomial", "tournament", seed)};
  if (a == "bee_colony")
    return pagmo::algorithm{pagmo::bee_colony(generations, static_cast<unsigned>(o.limit), seed)};
  if (a == "gwo") return pagmo::algorithm{pagmo::gwo(generations, seed)};
  // simulated_annealing: "generations" are its temperature adjustments.
  return pagmo::algorithm{pagmo::simulated_annealing(o.start_temperature, o.final_temperature,
                                                     std::max(1u, generations), 1, 20, 1.0, seed)};
}

}  // namespace

std::vector<std::string> PagmoAlgorithmNames() {
  std::vector<std::string> names;
  for (const auto& s : Specs()) names.push_back(s.name);
  return names;
}

void PagmoOptions::Validate() const {
  const AlgorithmSpec& spec = Spec(algorithm);
  if (population != 0 && population < spec.min_population)
    ThrowViolation(
        "PagmoOptions::population", population,
        "0 (automatic) or >= " + std::to_string(spec.min_population) + " for " + algorithm);
  if (generations < 0) ThrowViolation("PagmoOptions::generations", generations, ">= 0");
  if (!(sigma0 > 0 && sigma0 <= 1)) ThrowViolation("PagmoOptions::sigma0", sigma0, "in (0, 1]");
  if (!(ftol >= 0)) ThrowViolation("PagmoOptions::ftol", ftol, ">= 0");
  if (!(xtol >= 0)) ThrowViolation("PagmoOptions::xtol", xtol, ">= 0");
  const int max_variant = algorithm == "pso_gen" ? 6 : 18;
  if (variant < 0 || variant > max_variant)
    ThrowViolation("PagmoOptions::variant", variant,
                   "0 (default) or 1.." + std::to_string(max_variant));
  if (limit < 1) ThrowViolation("PagmoOptions::limit", limit, ">= 1");
  if (!(final_temperature > 0 && start_temperature > final_temperature))
    ThrowViolation("PagmoOptions::start_temperature", start_temperature, "> final_temperature > 0");
}

TunerOutcome PagmoTuner::Run(Objective& objective, const TuneOptions& options,
                             std::mt19937_64& rng) const {
  (void)options;
  const AlgorithmSpec& spec = Spec(options_.algorithm);
  const int n = static_cast<int>(objective.dimension());
  const int size = options_.population > 0 ? options_.population
                                           : std::max(spec.population(n), spec.min_population);
  const bool sized = options_.generations == 0;
  const long per_generation = spec.per_generation(size, n);
  const unsigned generations =
      sized ? static_cast<unsigned>(RoundsForBudget(objective.remaining(), size, per_generation))
            : static_cast<unsigned>(options_.generations);
  const unsigned algorithm_seed = static_cast<unsigned>(rng());
  const unsigned population_seed = static_cast<unsigned>(rng());
  const pagmo::problem problem{WrappedProblem{&objective}};
  pagmo::population population =
      spec.batch
          ? pagmo::population(problem, pagmo::bfe{pagmo::member_bfe{}},
                              static_cast<pagmo::population::size_type>(size), population_seed)
          : pagmo::population(problem, static_cast<pagmo::population::size_type>(size),
                              population_seed);
  MakeAlgorithm(options_, generations, algorithm_seed).evolve(population);
  // Back from evolve without the wrapper stopping it: pagmo's own rule ended the run.
  if (sized)
    return {Termination::kConverged, 0,
            "pagmo " + options_.algorithm + " stopped on its own tolerances (ftol/xtol) " +
                "before the budget"};
  return {Termination::kIterations, 0, "pagmo " + options_.algorithm + ": generations completed"};
}

TunerInfo PagmoInfo() {
  TunerInfo info;
  info.name = "pagmo";
  info.summary = "pagmo2 algorithms, pagmo:ALGO (" + JoinNames(PagmoAlgorithmNames()) + ")";
  info.budget_rule =
      "generations = 0 sizes the generation count to the budget at the start of the run, so "
      "the budget ends it; ftol / xtol (cmaes, xnes, sade, de1220; 0 = off) may end it "
      "earlier, reported as converged";
  info.has_variants = true;
  info.conformance = {{"pagmo:cmaes"}, {"pagmo:xnes"}, {"pagmo:sade"}, {"pagmo:pso_gen"}};
  info.make = [](const std::string& variant, Parameters& p, long budget) -> std::unique_ptr<Tuner> {
    (void)budget;  // sized in Run(), where the dimension is known
    RequireVariant("pagmo", variant, "pagmo:cmaes");
    PagmoOptions o;
    o.algorithm = variant;
    Spec(variant);  // unknown names list the valid ones
    p.Read("population", &o.population, "generations", &o.generations);
    if (variant == "cmaes" || variant == "xnes") p.Read("sigma0", &o.sigma0);
    if (variant == "cmaes" || variant == "xnes" || variant == "sade" || variant == "de1220")
      p.Read("ftol", &o.ftol, "xtol", &o.xtol);
    if (variant == "sade" || variant == "pso_gen") p.Read("variant", &o.variant);
    if (variant == "bee_colony") p.Read("limit", &o.limit);
    if (variant == "simulated_annealing")
      p.Read("start_temperature", &o.start_temperature, "final_temperature", &o.final_temperature);
    p.CheckAllRead("pagmo:" + variant);
    return std::make_unique<PagmoTuner>(o);
  };
  return info;
}

}  // namespace pzt::tune

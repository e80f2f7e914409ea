#include "pzt/tune/nlopt_tuner.hpp"

#include <nlopt.h>

#include <cmath>
#include <exception>
#include <memory>

#include "common.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/core/named_values.hpp"

namespace pzt::tune {

namespace {

// Returns NLOPT_NUM_ALGORITHMS for an unknown name.
nlopt_algorithm FindAlgorithm(const std::string& name) {
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a)
    if (name == nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a)))
      return static_cast<nlopt_algorithm>(a);
  return NLOPT_NUM_ALGORITHMS;
}

nlopt_algorithm RequireAlgorithm(const std::string& field, const std::string& name) {
  const nlopt_algorithm a = FindAlgorithm(name);
  if (a == NLOPT_NUM_ALGORITHMS) {
    throw InvalidArgument(
        "NloptOptions::" + field + " = '" + name +
        "' is not an NLopt algorithm; valid: " + JoinNames(NloptAlgorithmNames()));
  }
  return a;
}

// NLopt works on the unit cube: x = lower + z (upper - lower). The gains differ by four
// orders of magnitude, and unscaled, gradient and simplex methods move only the smallest one
// (L-BFGS stopped on xtol with Kp untouched).
struct Bridge {
  Objective* objective;
  nlopt_opt opt;
  std::exception_ptr error;
  bool stopped = false;
  std::vector<double> ToGains(const double* z) const {
    const Bounds& b = objective->bounds();
    std::vector<double> x(b.size());
    for (size_t i = 0; i < x.size(); ++i) x[i] = b.lower[i] + z[i] * (b.upper[i] - b.lower[i]);
    return x;
  }
};

// The C callback: nothing may propagate through NLopt's C frames.
double ObjectiveCallback(unsigned n, const double* z, double* grad, void* data) {
  auto* bridge = static_cast<Bridge*>(data);
  (void)n;
  try {
    const std::vector<double> point = bridge->ToGains(z);
    if (!grad) return bridge->objective->Value(point);
    std::vector<double> g;
    const double v = bridge->objective->ValueAndGradient(point, &g);
    const Bounds& b = bridge->objective->bounds();
    for (size_t i = 0; i < g.size(); ++i) grad[i] = g[i] * (b.upper[i] - b.lower[i]);
    return v;
  } catch (const StopRequested&) {
    bridge->stopped = true;
  } catch (...) {
    bridge->error = std::current_exception();
  }
  nlopt_force_stop(bridge->opt);
  return kNonFinitePenalty;
}

struct OptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};
using OptPtr = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

Termination MapResult(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED:
      return Termination::kConverged;
    case NLOPT_STOPVAL_REACHED:
      return Termination::kTarget;
    case NLOPT_MAXEVAL_REACHED:
      return Termination::kBudget;
    case NLOPT_MAXTIME_REACHED:
      return Termination::kTimeLimit;
    case NLOPT_FORCED_STOP:  // the wrapper's reason overrides this one
      return Termination::kCallbackStop;
    default:
      return Termination::kFailure;
  }
}

}  // namespace

std::vector<std::string> NloptAlgorithmNames() {
  std::vector<std::string> names;
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a)
    names.push_back(nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a)));
  return names;
}

void NloptOptions::Validate() const {
  RequireAlgorithm("algorithm", algorithm);
  RequireAlgorithm("local_algorithm", local_algorithm);
  if (std::isnan(xtol_rel)) ThrowViolation("NloptOptions::xtol_rel", xtol_rel, "not NaN");
  if (std::isnan(ftol_rel)) ThrowViolation("NloptOptions::ftol_rel", ftol_rel, "not NaN");
  if (population < 0) ThrowViolation("NloptOptions::population", population, ">= 0");
  if (!(initial_step >= 0 && initial_step <= 1))
    ThrowViolation("NloptOptions::initial_step", initial_step, "in [0, 1]");
}

TunerOutcome NloptTuner::Run(Objective& objective, const TuneOptions& options,
                             std::mt19937_64& rng) const {
  const unsigned n = static_cast<unsigned>(objective.dimension());
  const Bounds& b = objective.bounds();
  const nlopt_algorithm algorithm = RequireAlgorithm("algorithm", options_.algorithm);
  OptPtr opt(nlopt_create(algorithm, n));
  if (!opt) throw InvalidArgument("NLopt could not create " + options_.algorithm);
  // NLopt's stochastic algorithms draw from its own global generator; seed it from ours.
  nlopt_srand(static_cast<unsigned long>(rng()));
  nlopt_set_lower_bounds1(opt.get(), 0.0);
  nlopt_set_upper_bounds1(opt.get(), 1.0);
  nlopt_set_maxeval(opt.get(), static_cast<int>(std::min<long>(objective.remaining(), 1L << 30)));
  if (std::isfinite(options.time_limit_s)) nlopt_set_maxtime(opt.get(), options.time_limit_s);
  if (std::isfinite(options.target)) nlopt_set_stopval(opt.get(), options.target);
  const bool global = is_global();
  const double xtol = options_.xtol_rel >= 0 ? options_.xtol_rel : (global ? 0.0 : 1e-8);
  const double ftol = options_.ftol_rel >= 0 ? options_.ftol_rel : (global ? 0.0 : 1e-12);
  nlopt_set_xtol_rel(opt.get(), xtol);
  nlopt_set_ftol_rel(opt.get(), ftol);
  if (options_.population > 0) nlopt_set_population(opt.get(), options_.population);
  if (options_.initial_step > 0) {
    nlopt_set_initial_step1(opt.get(), options_.initial_step);
  }
  OptPtr local;
  if (algorithm == NLOPT_AUGLAG || algorithm == NLOPT_AUGLAG_EQ || algorithm == NLOPT_G_MLSL ||
      algorithm == NLOPT_G_MLSL_LDS || algorithm == NLOPT_GN_MLSL || algorithm == NLOPT_GD_MLSL ||
      algorithm == NLOPT_GN_MLSL_LDS || algorithm == NLOPT_GD_MLSL_LDS) {
    local.reset(nlopt_create(RequireAlgorithm("local_algorithm", options_.local_algorithm), n));
    nlopt_set_xtol_rel(local.get(), 1e-8);
    nlopt_set_ftol_rel(local.get(), 1e-12);
    nlopt_set_local_optimizer(opt.get(), local.get());
  }
  Bridge bridge{&objective, opt.get(), nullptr};
  nlopt_set_min_objective(opt.get(), ObjectiveCallback, &bridge);
  std::vector<double> z = detail::StartingPoint(b, options);
  for (unsigned i = 0; i < n; ++i) z[i] = (z[i] - b.lower[i]) / (b.upper[i] - b.lower[i]);
  double f = 0.0;
  const nlopt_result r = nlopt_optimize(opt.get(), z.data(), &f);
  if (bridge.error) std::rethrow_exception(bridge.error);
  if (r == NLOPT_INVALID_ARGS)
    throw InvalidArgument(
        "NLopt rejected the problem for " + options_.algorithm + ": " +
        (nlopt_get_errmsg(opt.get()) ? nlopt_get_errmsg(opt.get()) : "invalid arguments"));
  return {MapResult(r), static_cast<int>(r), std::string("NLopt: ") + nlopt_result_to_string(r)};
}

TunerInfo NloptInfo() {
  TunerInfo info;
  info.name = "nlopt";
  info.summary = "any NLopt algorithm, nlopt:ALGO (e.g. nlopt:GN_DIRECT_L, nlopt:LN_BOBYQA)";
  info.has_variants = true;
  // The evolution strategies ISRES and ESCH converge slowly near an optimum: five times the
  // budget; ESCH does not get within 1 % on Rosenbrock or the PID problem even so, and is
  // held to 20 % (docs/tune.md).
  info.conformance = {{"nlopt:GN_DIRECT_L"},    {"nlopt:GN_CRS2_LM"}, {"nlopt:GN_ISRES", 5},
                      {"nlopt:GN_ESCH", 5, 20}, {"nlopt:LN_COBYLA"},  {"nlopt:LN_BOBYQA"},
                      {"nlopt:LN_NELDERMEAD"},  {"nlopt:LN_SBPLX"},   {"nlopt:LD_LBFGS"},
                      {"nlopt:LD_SLSQP"}};
  info.budget_rule =
      "maxeval = the budget; local algorithms also stop on xtol_rel / ftol_rel (converged), "
      "global ones only on the budget unless xtol_rel / ftol_rel are given";
  // NLopt's random generator is thread-local (Debian builds it with TLS) and each run seeds
  // it on its own thread, so runs may overlap.
  info.concurrent_runs = true;
  info.make = [](const std::string& variant, Parameters& p, long budget) -> std::unique_ptr<Tuner> {
    (void)budget;  // Run() gives NLopt the wrapper's remaining evaluations as maxeval
    RequireVariant("nlopt", variant, "nlopt:LN_BOBYQA");
    NloptOptions o;
    o.algorithm = variant;
    p.Read("xtol_rel", &o.xtol_rel, "ftol_rel", &o.ftol_rel, "local_algorithm", &o.local_algorithm,
           "population", &o.population, "initial_step", &o.initial_step);
    p.CheckAllRead("nlopt");
    return std::make_unique<NloptTuner>(o);
  };
  return info;
}

}  // namespace pzt::tune

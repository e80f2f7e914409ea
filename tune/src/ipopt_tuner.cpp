#include "pzt/tune/ipopt_tuner.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <exception>

#include "common.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/core/named_values.hpp"

namespace pzt::tune {

void IpoptOptions::Validate() const {
  if (!(tolerance > 0)) ThrowViolation("IpoptOptions::tolerance", tolerance, "> 0");
  if (max_iterations < 0) ThrowViolation("IpoptOptions::max_iterations", max_iterations, ">= 0");
  if (print_level < 0 || print_level > 12)
    ThrowViolation("IpoptOptions::print_level", print_level, "in [0, 12]");
}

namespace {

using Ipopt::Index;
using Ipopt::Number;

class Nlp : public Ipopt::TNLP {
 public:
  Nlp(Objective& objective, std::vector<double> start, bool constrained)
      : objective_(objective),
        start_(std::move(start)),
        n_(static_cast<Index>(objective.dimension())),
        m_(constrained ? objective.problem().constraint_count() : 0) {}

  std::exception_ptr error;
  bool stopped = false;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& style) override {
    n = n_;
    m = m_;
    nnz_jac_g = n_ * m_;  // dense: a few gains
    nnz_h_lag = 0;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    const Bounds& b = objective_.bounds();
    std::copy(b.lower.begin(), b.lower.begin() + n, x_l);
    std::copy(b.upper.begin(), b.upper.begin() + n, x_u);
    for (Index i = 0; i < m; ++i) {
      g_l[i] = -1e19;  // Ipopt's "no bound"
      g_u[i] = 0.0;
    }
    return true;
  }

  bool get_scaling_parameters(Number& obj_scaling, bool& use_x_scaling, Index n, Number* x_scaling,
                              bool& use_g_scaling, Index m, Number* g_scaling) override {
    // The gains differ by four orders of magnitude: scale each to the width of its box.
    const Bounds& b = objective_.bounds();
    obj_scaling = 1.0;
    use_x_scaling = true;
    for (Index i = 0; i < n; ++i) x_scaling[i] = 1.0 / (b.upper[i] - b.lower[i]);
    use_g_scaling = m > 0;
    for (Index i = 0; i < m; ++i) g_scaling[i] = 1.0;
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    if (init_x) std::copy(start_.begin(), start_.begin() + n, x);
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    return Guarded([&] {
      Ensure(n, x, false);
      f = f_;
    });
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    return Guarded([&] {
      Ensure(n, x, true);
      std::copy(grad_.begin(), grad_.end(), grad);
    });
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    return Guarded([&] {
      Ensure(n, x, false);
      std::copy(g_.begin(), g_.begin() + m, g);
    });
  }
  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* row, Index* col,
                  Number* values) override {
    if (!values) {
      for (Index i = 0; i < m; ++i)
        for (Index j = 0; j < n; ++j) {
          row[i * n + j] = i;
          col[i * n + j] = j;
        }
      return true;
    }
    return Guarded([&] {
      Ensure(n, x, true);
      std::copy(jac_.begin(), jac_.end(), values);
    });
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index, Number, Number, Number, Number, Number,
                             Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    return !error && !stopped && !objective_.CheckStop();
  }

  void finalize_solution(Ipopt::SolverReturn, Index, const Number*, const Number*, const Number*,
                         Index, const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {}

 private:
  template <class F>
  bool Guarded(F&& f) {
    if (error || stopped) return false;
    try {
      f();
      return true;
    } catch (const StopRequested&) {
      stopped = true;
    } catch (...) {
      error = std::current_exception();
    }
    return false;
  }

  // Evaluates at x unless the cache holds it (with gradients when asked).
  void Ensure(Index n, const Number* x, bool with_gradient) {
    std::vector<double> point(x, x + n);
    if (point == x_ && (have_gradient_ || !with_gradient)) return;
    x_.clear();
    if (m_ > 0) {
      f_ = objective_.ConstrainedValue(point, with_gradient ? &grad_ : nullptr, &g_,
                                       with_gradient ? &jac_ : nullptr);
    } else if (with_gradient) {
      f_ = objective_.ValueAndGradient(point, &grad_);
    } else {
      f_ = objective_.Value(point);
    }
    x_ = point;
    have_gradient_ = with_gradient;
  }

  Objective& objective_;
  std::vector<double> start_;
  Index n_, m_;
  std::vector<double> x_, grad_, g_, jac_;
  double f_ = 0.0;
  bool have_gradient_ = false;
};

constexpr NamedValue<Ipopt::ApplicationReturnStatus> kStatusNames[] = {
    {Ipopt::Solve_Succeeded, "Solve_Succeeded"},
    {Ipopt::Solved_To_Acceptable_Level, "Solved_To_Acceptable_Level"},
    {Ipopt::Search_Direction_Becomes_Too_Small, "Search_Direction_Becomes_Too_Small"},
    {Ipopt::User_Requested_Stop, "User_Requested_Stop"},
    {Ipopt::Maximum_Iterations_Exceeded, "Maximum_Iterations_Exceeded"},
    {Ipopt::Restoration_Failed, "Restoration_Failed"},
    {Ipopt::Unrecoverable_Exception,
     "Unrecoverable_Exception (an evaluation failed where Ipopt cannot back off)"}};

std::string StatusName(Ipopt::ApplicationReturnStatus s) {
  if (const auto* entry = FindValue(kStatusNames, s)) return entry->name;
  return "status " + std::to_string(static_cast<int>(s));
}

Termination MapStatus(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
    case Ipopt::Search_Direction_Becomes_Too_Small:
    case Ipopt::Feasible_Point_Found:
      return Termination::kConverged;
    case Ipopt::User_Requested_Stop:  // the wrapper's reason overrides this one
      return Termination::kCallbackStop;
    case Ipopt::Maximum_Iterations_Exceeded:
      return Termination::kIterations;
    case Ipopt::Maximum_CpuTime_Exceeded:
      return Termination::kTimeLimit;
    default:
      return Termination::kFailure;
  }
}

}  // namespace

TunerOutcome IpoptTuner::Run(Objective& objective, const TuneOptions& options,
                             std::mt19937_64& rng) const {
  (void)rng;  // Ipopt is deterministic
  const Problem& problem = objective.problem();
  const bool constrained =
      options_.use_constraints && problem.constraint_count() > 0 && problem.provides_gradient();
  Ipopt::SmartPtr<Nlp> nlp =
      new Nlp(objective, detail::StartingPoint(objective.bounds(), options), constrained);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  auto& o = *app->Options();
  o.SetIntegerValue("print_level", options_.print_level);
  o.SetStringValue("sb", "yes");  // no banner
  o.SetNumericValue("tol", options_.tolerance);
  o.SetIntegerValue("max_iter", options_.max_iterations);
  o.SetStringValue("hessian_approximation", "limited-memory");
  o.SetStringValue("nlp_scaling_method", "user-scaling");
  // Bounds are hard: never evaluate outside them, not even by Ipopt's relaxation.
  o.SetNumericValue("bound_relax_factor", 0.0);
  o.SetStringValue("honor_original_bounds", "yes");
  if (std::isfinite(options.time_limit_s)) o.SetNumericValue("max_cpu_time", options.time_limit_s);
  if (app->Initialize() != Ipopt::Solve_Succeeded)
    throw InvalidArgument("Ipopt could not be initialised");
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  if (nlp->error) std::rethrow_exception(nlp->error);
  return {MapStatus(status), static_cast<int>(status), "Ipopt: " + StatusName(status)};
}

TunerInfo IpoptInfo() {
  TunerInfo info;
  info.name = "ipopt";
  info.summary = "Ipopt interior point, gradients by autodiff (finite differences as fallback)";
  info.budget_rule =
      "max_iterations = the budget unless given (every iteration evaluates at least once), "
      "so the budget or Ipopt's convergence test (tolerance: converged) ends the run";
  // Ipopt 3.11's MUMPS linear solver keeps global state: one Ipopt solve at a time.
  info.concurrent_runs = false;
  info.conformance = {{"ipopt"}};
  info.make = OptionsFactory<IpoptTuner, IpoptOptions>(
      "ipopt", [](Parameters& p, long budget, IpoptOptions* o) {
        p.Read("tolerance", &o->tolerance);
        if (budget > 0 && !p.Has("max_iterations"))
          o->max_iterations = static_cast<int>(std::min<long>(budget, 1L << 30));
        p.Read("max_iterations", &o->max_iterations, "use_constraints", &o->use_constraints,
               "print_level", &o->print_level);
      });
  return info;
}

}  // namespace pzt::tune

#include "pzt/tune/ga.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "common.hpp"
#include "pzt/core/errors.hpp"

namespace pzt::tune {

void GaOptions::Validate() const {
  if (population < 2) ThrowViolation("GaOptions::population", population, ">= 2");
  if (generations < 1) ThrowViolation("GaOptions::generations", generations, ">= 1");
  if (tournament_size < 1 || tournament_size > population)
    ThrowViolation("GaOptions::tournament_size", tournament_size, "1 <= size <= population");
  if (crossover != "sbx" && crossover != "blx")
    ThrowViolation("GaOptions::crossover", crossover, "sbx or blx");
  const auto probability = [](const char* field, double v) {
    if (!(v >= 0 && v <= 1)) ThrowViolation(std::string("GaOptions::") + field, v, "in [0, 1]");
  };
  const auto finite_non_negative = [](const char* field, double v) {
    if (!(v >= 0 && std::isfinite(v)))
      ThrowViolation(std::string("GaOptions::") + field, v, ">= 0, finite");
  };
  probability("crossover_probability", crossover_probability);
  finite_non_negative("sbx_eta", sbx_eta);
  finite_non_negative("blx_alpha", blx_alpha);
  if (mutation != "polynomial" && mutation != "gaussian")
    ThrowViolation("GaOptions::mutation", mutation, "polynomial or gaussian");
  probability("mutation_probability", mutation_probability);
  finite_non_negative("polynomial_eta", polynomial_eta);
  if (!(gaussian_sigma > 0 && std::isfinite(gaussian_sigma)))
    ThrowViolation("GaOptions::gaussian_sigma", gaussian_sigma, "> 0, finite");
  if (elite_count < 0 || elite_count >= population)
    ThrowViolation("GaOptions::elite_count", elite_count, "0 <= elite_count < population");
}

namespace {

using detail::Uniform01;

// SBX on one gene within [lo, hi] (Deb & Beyer 2001, the bounded spread factor).
void Sbx(double eta, double lo, double hi, std::mt19937_64& rng, double* a, double* b) {
  if (std::abs(*a - *b) < 1e-14 * (hi - lo)) return;
  const double y1 = std::min(*a, *b), y2 = std::max(*a, *b);
  const double u = Uniform01(rng);
  auto child = [&](double beta_bound) {
    const double alpha = 2.0 - std::pow(beta_bound, -(eta + 1.0));
    const double betaq = u <= 1.0 / alpha ? std::pow(u * alpha, 1.0 / (eta + 1.0))
                                          : std::pow(1.0 / (2.0 - u * alpha), 1.0 / (eta + 1.0));
    return betaq;
  };
  const double bq1 = child(1.0 + 2.0 * (y1 - lo) / (y2 - y1));
  const double bq2 = child(1.0 + 2.0 * (hi - y2) / (y2 - y1));
  const double c1 = 0.5 * ((y1 + y2) - bq1 * (y2 - y1));
  const double c2 = 0.5 * ((y1 + y2) + bq2 * (y2 - y1));
  const bool swap = Uniform01(rng) < 0.5;
  *a = std::clamp(swap ? c2 : c1, lo, hi);
  *b = std::clamp(swap ? c1 : c2, lo, hi);
}

void Blx(double alpha, double lo, double hi, std::mt19937_64& rng, double* a, double* b) {
  const double y1 = std::min(*a, *b), y2 = std::max(*a, *b);
  const double ext = alpha * (y2 - y1);
  std::uniform_real_distribution<double> d(y1 - ext, y2 + ext);
  *a = std::clamp(d(rng), lo, hi);
  *b = std::clamp(d(rng), lo, hi);
}

// Polynomial mutation, the bounded form used in NSGA-II.
double Polynomial(double eta, double lo, double hi, double y, std::mt19937_64& rng) {
  const double d1 = (y - lo) / (hi - lo), d2 = (hi - y) / (hi - lo);
  const double u = Uniform01(rng);
  const double p = 1.0 / (eta + 1.0);
  double dq;
  if (u < 0.5) {
    const double v = 2.0 * u + (1.0 - 2.0 * u) * std::pow(1.0 - d1, eta + 1.0);
    dq = std::pow(v, p) - 1.0;
  } else {
    const double v = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * std::pow(1.0 - d2, eta + 1.0);
    dq = 1.0 - std::pow(v, p);
  }
  return std::clamp(y + dq * (hi - lo), lo, hi);
}

}  // namespace

TunerOutcome Ga::Run(Objective& objective, const TuneOptions& options, std::mt19937_64& rng) const {
  (void)options;
  const GaOptions& o = options_;
  const Bounds& b = objective.bounds();
  const size_t n = b.size();
  const size_t pop = static_cast<size_t>(o.population);
  const double pm = o.mutation_probability > 0 ? o.mutation_probability : 1.0 / double(n);
  std::vector<double> x;
  for (size_t i = 0; i < pop; ++i) detail::AppendUniform(b, rng, &x);
  std::vector<double> fx = objective.Batch(x);
  std::uniform_int_distribution<size_t> pick(0, pop - 1);
  auto tournament = [&] {
    size_t best = pick(rng);
    for (int k = 1; k < o.tournament_size; ++k) {
      const size_t c = pick(rng);
      if (fx[c] < fx[best]) best = c;
    }
    return best;
  };
  for (int g = 1; g < o.generations && !objective.CheckStop(); ++g) {
    std::vector<size_t> order(pop);
    std::iota(order.begin(), order.end(), 0);
    // Stable: ties keep their index order, so the elite is a deterministic choice.
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t c) { return fx[a] < fx[c]; });
    const size_t elite = static_cast<size_t>(o.elite_count);
    std::vector<double> children;
    while (children.size() < (pop - elite) * n) {
      const size_t pa = tournament(), pb = tournament();
      std::vector<double> a(x.begin() + pa * n, x.begin() + (pa + 1) * n);
      std::vector<double> c(x.begin() + pb * n, x.begin() + (pb + 1) * n);
      if (Uniform01(rng) < o.crossover_probability) {
        for (size_t i = 0; i < n; ++i) {
          if (o.crossover == "blx")
            Blx(o.blx_alpha, b.lower[i], b.upper[i], rng, &a[i], &c[i]);
          else if (Uniform01(rng) < 0.5)  // SBX crosses each gene with probability 1/2
            Sbx(o.sbx_eta, b.lower[i], b.upper[i], rng, &a[i], &c[i]);
        }
      }
      for (auto* child : {&a, &c}) {
        for (size_t i = 0; i < n; ++i) {
          if (Uniform01(rng) >= pm) continue;
          double& y = (*child)[i];
          if (o.mutation == "gaussian") {
            std::normal_distribution<double> d(0.0, o.gaussian_sigma * (b.upper[i] - b.lower[i]));
            y = std::clamp(y + d(rng), b.lower[i], b.upper[i]);
          } else {
            y = Polynomial(o.polynomial_eta, b.lower[i], b.upper[i], y, rng);
          }
        }
        if (children.size() < (pop - elite) * n)
          children.insert(children.end(), child->begin(), child->end());
      }
    }
    const std::vector<double> fc = objective.Batch(children);
    std::vector<double> next_x, next_f;
    for (size_t e = 0; e < elite; ++e) {
      next_x.insert(next_x.end(), x.begin() + order[e] * n, x.begin() + (order[e] + 1) * n);
      next_f.push_back(fx[order[e]]);
    }
    next_x.insert(next_x.end(), children.begin(), children.end());
    next_f.insert(next_f.end(), fc.begin(), fc.end());
    x = std::move(next_x);
    fx = std::move(next_f);
  }
  return {Termination::kIterations, 0, "generations completed"};
}

TunerInfo GaInfo() {
  TunerInfo info;
  info.name = "ga";
  info.summary = "real-coded GA: tournament, SBX or BLX-alpha, polynomial or Gaussian mutation";
  info.budget_rule =
      "generations sized so that population + (generations - 1) (population - elite_count) "
      ">= budget unless given; the budget ends the run part-way through the last generation; "
      "no convergence test";
  info.conformance = {{"ga"}};
  info.make = OptionsFactory<Ga, GaOptions>("ga", [](Parameters& p, long budget, GaOptions* o) {
    p.Read("population", &o->population, "tournament_size", &o->tournament_size, "crossover",
           &o->crossover, "crossover_probability", &o->crossover_probability, "sbx_eta",
           &o->sbx_eta, "blx_alpha", &o->blx_alpha, "mutation", &o->mutation,
           "mutation_probability", &o->mutation_probability, "polynomial_eta", &o->polynomial_eta,
           "gaussian_sigma", &o->gaussian_sigma, "elite_count", &o->elite_count);
    // Sized after population and elite_count are known; each generation after the first
    // evaluates population - elite_count children.
    if (budget > 0 && !p.Has("generations") && o->elite_count < o->population)
      o->generations = 1 + RoundsForBudget(budget, o->population, o->population - o->elite_count);
    p.Read("generations", &o->generations);
  });
  return info;
}

}  // namespace pzt::tune

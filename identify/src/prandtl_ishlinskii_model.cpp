#include "pzt/identify/prandtl_ishlinskii_model.hpp"

#include <limits>
#include <memory>
#include <sstream>

#include <Eigen/Dense>

#include "pzt/core/errors.hpp"
#include "pzt/identify/model_cost.hpp"

namespace pzt::identify {

namespace {

using PI = PrandtlIshlinskiiModel;

ParameterInfo Linear(const std::string& name, const std::string& unit, double scale, bool free) {
  ParameterInfo info;
  info.name = name;
  info.unit = unit;
  info.positive = false;  // may be 0: bounded below where it must not be negative
  info.scale = scale;
  info.free_by_default = free;
  info.default_value = 0.0;
  return info;
}

std::string CreepName(int c) {
  std::ostringstream name;
  name << "creep_" << PI::kCreepTau_s[c] << "s";
  return name.str();
}

// The grid's candidate: the linear terms' values by least squares for one lag.
struct Candidate {
  double m = 0.0, b = 0.0, sse = std::numeric_limits<double>::infinity();
  std::vector<double> linear;
};

// Least squares of target ~ a w with w_j >= 0 where nonnegative[j], the others free: the
// active-set method of Lawson and Hanson (Solving Least Squares Problems, 1974, ch. 23), which
// ends at the constrained minimum. Eigen 3.4 has no NNLS module; the passive set's least
// squares are Eigen's QR.
Eigen::VectorXd NonNegativeLeastSquares(const Eigen::MatrixXd& a, const Eigen::VectorXd& target,
                                        const std::vector<bool>& nonnegative) {
  const Eigen::Index columns = a.cols();
  std::vector<bool> passive(static_cast<size_t>(columns));
  for (Eigen::Index j = 0; j < columns; ++j) passive[size_t(j)] = !nonnegative[size_t(j)];
  auto solve_passive = [&] {
    std::vector<Eigen::Index> keep;
    for (Eigen::Index j = 0; j < columns; ++j)
      if (passive[size_t(j)]) keep.push_back(j);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(columns);
    if (keep.empty()) return z;
    Eigen::MatrixXd sub(a.rows(), Eigen::Index(keep.size()));
    for (size_t j = 0; j < keep.size(); ++j) sub.col(Eigen::Index(j)) = a.col(keep[j]);
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(sub);
    qr.setThreshold(1e-12);
    const Eigen::VectorXd x = qr.solve(target);
    for (size_t j = 0; j < keep.size(); ++j) z(keep[j]) = x(Eigen::Index(j));
    return z;
  };
  Eigen::VectorXd w = solve_passive();
  const double tolerance = 1e-12 * std::max(1.0, (a.transpose() * target).cwiseAbs().maxCoeff());
  for (int outer = 0; outer < 3 * int(columns); ++outer) {
    const Eigen::VectorXd gradient = a.transpose() * (target - a * w);
    Eigen::Index enter = -1;
    for (Eigen::Index j = 0; j < columns; ++j)
      if (!passive[size_t(j)] && gradient(j) > tolerance &&
          (enter < 0 || gradient(j) > gradient(enter)))
        enter = j;
    if (enter < 0) break;  // the Kuhn-Tucker conditions hold
    passive[size_t(enter)] = true;
    for (int inner = 0; inner < int(columns); ++inner) {
      const Eigen::VectorXd z = solve_passive();
      double step = 1.0;
      for (Eigen::Index j = 0; j < columns; ++j)
        if (passive[size_t(j)] && nonnegative[size_t(j)] && z(j) <= 0)
          step = std::min(step, w(j) / (w(j) - z(j)));
      w += step * (z - w);
      if (step >= 1.0) break;
      for (Eigen::Index j = 0; j < columns; ++j)
        if (passive[size_t(j)] && nonnegative[size_t(j)] && w(j) <= 0) {
          passive[size_t(j)] = false;
          w(j) = 0.0;
        }
    }
  }
  return w;
}

}  // namespace

PI::PrandtlIshlinskiiModel()
    : tag_("pi"),
      summary_(
          "Prandtl-Ishlinskii: 15 play operators (weights >= 0, thresholds within the "
          "training half-range) into m x'' + b x' + k x = k v; optional u^2 and creep") {
  const StageParams thesis;
  ParameterInfo m{"m", "kg", true, 1.0, true, thesis.m_kg, 2.0};
  ParameterInfo b{"b", "N s/m", true, 1.0, true, thesis.b_Ns_per_m, 2.0};
  ParameterInfo k{"k", "N/m", true, 1.0, false, thesis.k_N_per_m};
  ParameterInfo r_max{"r_max", "V", true, 1.0, false, 1.0, 0.0};
  r_max.from_logs = true;  // half the training input's range (ValuesFromLogs)
  params_ = {m, b, k, r_max};
  for (int j = 0; j < kOperators; ++j) {
    ParameterInfo w = Linear("w" + std::to_string(j), "m/V", 1e-7, true);
    w.lower = 0.0;  // a bound, not a logarithm: a weight at 0 keeps its Jacobian column
    params_.push_back(w);
  }
  params_.push_back(Linear("g2", "m/V^2", 1e-9, false));
  for (int c = 0; c < kCreep; ++c) params_.push_back(Linear(CreepName(c), "m/V", 1e-7, false));
}

const std::string& PI::InputUnit() const {
  static const std::string unit = "V";
  return unit;
}

const std::vector<ParameterInfo>& PI::InitialStates() const {
  // Under rest nothing is free: the mechanics at equilibrium with the first sample's drive.
  static const std::vector<ParameterInfo> states = {
      {"x0", "m", false, 1e-6, false, 0.0},
      {"v0", "m/s", false, 1e-3, false, 0.0},
  };
  return states;
}

const std::vector<Combination>& PI::Identifiable() const {
  return FindModel(kDefaultModel)->Identifiable();  // m/k and b/k, the stage's mechanics
}

std::string PI::CheckFreeSet(const std::vector<bool>& free,
                             const std::vector<double>& values) const {
  if (free[kRMax])
    throw InvalidArgument(Tag() +
                          ": r_max (the thresholds' span) is placed from the training input's "
                          "range, not fitted; fix it (--fix r_max=VALUE) to place it yourself");
  if (free[kM] && free[kB] && free[kK])
    throw InvalidArgument(Tag() +
                          ": m, b and k are all free; only m/k and b/k are identifiable "
                          "from voltage and displacement, fix one (e.g. --fix k=3e5)");
  std::ostringstream note;
  for (int i : {kM, kB, kK})
    if (!free[i]) {
      note << params_[i].name << " is fixed at " << values[i] << " " << params_[i].unit
           << ": only m/k and b/k are identifiable, so the other two are relative to it. ";
      break;
    }
  note << "The play thresholds are r_j = j r_max / " << kOperators << ", j = 0.." << kOperators - 1
       << (free[kRMax] ? "" : " (r_max: half the training input's range unless fixed)") << ".";
  return note.str();
}

std::vector<double> PI::ValuesFromLogs(const std::vector<StageLog>& logs,
                                       std::vector<double> values) const {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const StageLog& log : logs)
    for (double u : log.u_V) {
      lo = std::min(lo, u);
      hi = std::max(hi, u);
    }
  if (!(hi > lo))
    throw InvalidArgument(Tag() +
                          ": the training input is constant; the play thresholds are "
                          "placed within its range, which needs a moving input");
  values[kRMax] = 0.5 * (hi - lo);
  return values;
}

const PI::Basis& PI::BasisOf(const SampledSignal& input, double r_max_V, InitialStateKind initial,
                             InputHold hold) {
  thread_local std::vector<double> times, values;
  thread_local double cached_r = std::nan(""), cached_kind = -1, cached_hold = -1;
  thread_local Basis basis;
  const bool rest = initial == InitialStateKind::kRest;
  if (input.times() == times && input.values() == values && r_max_V == cached_r &&
      cached_kind == double(rest) && cached_hold == double(hold))
    return basis;
  times = input.times();
  values = input.values();
  cached_r = r_max_V;
  cached_kind = double(rest);
  cached_hold = double(hold);
  const size_t n = times.size();
  basis.columns.assign(n, {});
  std::array<double, kOperators> play{};  // the operators' memory: 0 at 0 V
  std::array<double, kCreep> lag{};
  for (int c = 0; c < kCreep; ++c) lag[c] = rest ? values.front() : 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double u = values[i];
    for (int j = 0; j < kOperators; ++j) {
      const double r = r_max_V * j / kOperators;
      play[j] = std::max(u - r, std::min(u + r, play[j]));
      basis.columns[i][j] = play[j];
    }
    basis.columns[i][kOperators] = u * u;
    if (i > 0) {  // the lags' exact update over the interval, the input linear or held
      const double h = times[i] - times[i - 1], u0 = values[i - 1];
      const double slope = hold == InputHold::kZeroOrderHold ? 0.0 : (u - u0) / h;
      const double end = hold == InputHold::kZeroOrderHold ? u0 : u;
      for (int c = 0; c < kCreep; ++c) {
        const double tau = kCreepTau_s[c], e = std::exp(-h / tau);
        lag[c] = end - tau * slope + e * (lag[c] - u0 + tau * slope);
      }
    }
    for (int c = 0; c < kCreep; ++c) basis.columns[i][kOperators + 1 + c] = lag[c];
  }
  return basis;
}

std::vector<double> PI::DefaultStart(const std::vector<StageLog>& logs,
                                     const std::vector<bool>& given, std::vector<double> values,
                                     InitialStateKind initial, const ModelOptions& options) const {
  if (logs.empty()) throw InvalidArgument("DefaultStart: no logs");
  if (std::all_of(given.begin(), given.end(), [](bool g) { return g; })) return values;
  const StageLog& log = logs.front();
  // The search is deterministic and the global search asks for it more than once (each
  // initial state, each re-gridding): the last answer is kept, per thread.
  struct Asked {
    std::vector<double> t, u, y, values;
    std::vector<bool> given;
    InitialStateKind initial;
    InputHold hold;
    double stability_fraction;
    bool operator==(const Asked& o) const {
      return t == o.t && u == o.u && y == o.y && values == o.values && given == o.given &&
             initial == o.initial && hold == o.hold && stability_fraction == o.stability_fraction;
    }
  };
  thread_local Asked last_asked;
  thread_local std::vector<double> last_answer;
  const Asked asked{log.t_s,
                    log.u_V,
                    log.y_m,
                    values,
                    given,
                    initial,
                    options.input_hold,
                    options.stability_fraction};
  if (!last_answer.empty() && asked == last_asked) return last_answer;
  last_answer = Search(log, given, values, initial, options);
  last_asked = asked;
  return last_answer;
}

std::vector<double> PI::Search(const StageLog& log, const std::vector<bool>& given,
                               std::vector<double> values, InitialStateKind initial,
                               const ModelOptions& options) const {
  const SampledSignal input(log.t_s, log.u_V, log.file);
  const SimulationInput setup{
      &input, initial == InitialStateKind::kEstimate ? InitialStateKind::kZeroHistory : initial,
      &options};
  const size_t n = log.size();
  // The linear terms to solve: the non-given ones (a fixed term, e.g. g2 by default, is given).
  std::vector<int> solved;
  for (int c = 0; c < kLinear; ++c)
    if (!given[size_t(kWeight0 + c)]) solved.push_back(kWeight0 + c);
  // For one lag (m, b at the given k), each solved term's response alone (a unit value, the
  // others 0), and the given terms' response together: the output is their sum (plus offset).
  auto score = [&](double m, double b) {
    Candidate c{m, b, std::numeric_limits<double>::infinity(), {}};
    std::vector<double> p = values;
    p[kM] = m;
    p[kB] = b;
    for (int s : solved) p[size_t(s)] = 0.0;
    Eigen::MatrixXd a(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(solved.size()) + 1);
    Eigen::VectorXd target(static_cast<Eigen::Index>(n));
    const std::vector<double> zero(kStates, 0.0);
    auto run = [&](const std::vector<double>& q, auto&& store) {
      return Simulate(q.data(), setup, zero.data(),
                      [&](size_t i, double x, double) { store(Eigen::Index(i), x); });
    };
    if (!run(p, [&](Eigen::Index i, double x) { target(i) = log.y_m[size_t(i)] - x; })) return c;
    for (size_t s = 0; s < solved.size(); ++s) {
      std::vector<double> q = p;
      for (int j = kWeight0; j < kParameters; ++j) q[size_t(j)] = 0.0;
      q[size_t(solved[s])] = 1.0;
      q[kRMax] = values[kRMax];
      ModelOptions loose = options;
      loose.divergence_limit_m = std::numeric_limits<double>::infinity();
      const SimulationInput unit_setup{setup.input, setup.initial, &loose};
      if (!Simulate(q.data(), unit_setup, zero.data(),
                    [&](size_t i, double x, double) { a(Eigen::Index(i), Eigen::Index(s)) = x; }))
        return c;
    }
    a.col(a.cols() - 1).setOnes();  // the offset
    Eigen::VectorXd norm = a.colwise().norm();
    for (Eigen::Index j = 0; j < a.cols(); ++j)
      if (norm(j) > 0) a.col(j) /= norm(j);
    std::vector<bool> nonnegative(size_t(a.cols()), false);
    for (size_t s = 0; s < solved.size(); ++s)
      nonnegative[s] = params_[size_t(solved[s])].lower >= 0.0;
    // The same problem in columns + 1 rows: R of the QR of [a target] (||a w - target|| =
    // ||R_a w - q|| with [R_a q] = R), so the active-set passes factor small matrices.
    Eigen::MatrixXd stacked(a.rows(), a.cols() + 1);
    stacked << a, target;
    if (!stacked.allFinite()) return c;
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(stacked);
    const Eigen::Index rows = std::min(stacked.rows(), stacked.cols());
    const Eigen::MatrixXd r =
        qr.matrixQR().topRows(rows).template triangularView<Eigen::Upper>().toDenseMatrix();
    const Eigen::MatrixXd r_a = r.leftCols(a.cols());
    const Eigen::VectorXd q = r.col(a.cols());
    const Eigen::VectorXd w = NonNegativeLeastSquares(r_a, q, nonnegative);
    if (!w.allFinite()) return c;
    c.sse = (q - r_a * w).squaredNorm();
    for (size_t s = 0; s < solved.size(); ++s)
      c.linear.push_back(norm(Eigen::Index(s)) > 0 ? w(Eigen::Index(s)) / norm(Eigen::Index(s))
                                                   : 0.0);
    return c;
  };
  // The lag (variable projection: the linear terms solved for each): the slow time constant
  // b/k from 2 sample intervals to 1/20 of the log with the fast one 20 times shorter, then a
  // pattern search over both time constants (log steps from a factor 2, halved 8 times), so the
  // start is the projected problem's minimum and the fit has only the joint refinement to do.
  const double dt = log.MedianInterval_s(), duration = log.t_s.back() - log.t_s.front();
  const double k = values[kK];
  const double tau_lo = 2 * dt, tau_hi = std::max(0.05 * duration, 4 * dt);
  Candidate best;
  double best_slow = 0.0, best_ratio = 20.0;
  auto try_tau = [&](double tau_slow, double ratio) {
    const double tau_fast = tau_slow / ratio;
    const double m = given[kM] ? values[kM] : tau_slow * tau_fast * k;
    const double b = given[kB] ? values[kB] : (tau_slow + tau_fast) * k;
    const Candidate c = score(m, b);
    if (!(c.sse < best.sse)) return false;
    best = c;
    best_slow = tau_slow;
    best_ratio = ratio;
    return true;
  };
  const bool lag_given = given[kM] && given[kB];
  const int steps = lag_given ? 1 : 10;
  for (int i = 0; i < steps; ++i)
    try_tau(tau_lo * std::pow(tau_hi / tau_lo, i / std::max(1.0, steps - 1.0)), 20.0);
  for (double step = std::log(2.0); !lag_given && step > std::log(2.0) / 300; step /= 2)
    for (bool moved = true; moved;) {
      moved = false;
      for (double f : {std::exp(step), std::exp(-step)}) {
        if (try_tau(best_slow * f, best_ratio)) moved = true;
        if (best_ratio * f > 1.0 && try_tau(best_slow, best_ratio * f)) moved = true;
      }
    }
  if (!std::isfinite(best.sse))
    throw InvalidArgument(log.file + ": no default start simulates this log; give start values");
  values[kM] = given[kM] ? values[kM] : best.m;
  values[kB] = given[kB] ? values[kB] : best.b;
  for (size_t s = 0; s < solved.size(); ++s) values[size_t(solved[s])] = best.linear[s];
  return values;
}

ModelExample PI::Example() const {
  ModelExample example;
  const StageParams thesis;
  example.values.assign(kParameters, 0.0);
  example.values[kK] = thesis.k_N_per_m;
  // 0.5 s at 10 kHz: a 20 Hz sine about 40 V whose amplitude falls from 36 V to 0 (nested
  // loops: every threshold reverses), with 2-400 Hz at 2 V RMS for the lag.
  SetExampleMultisine(1e4, 5001, 40.0, 2.0, 2.0, 400.0, &example);
  const double duration_s = example.t_s.back(), kPi = 3.14159265358979323846;
  for (size_t i = 0; i < example.t_s.size(); ++i) {
    const double t = example.t_s[i];
    example.u[i] += 36.0 * (1.0 - t / duration_s) * std::sin(2 * kPi * 20.0 * t);
  }
  example.values[kM] = thesis.m_kg;
  example.values[kB] = thesis.b_Ns_per_m;
  StageLog log;
  log.u_V = example.u;
  example.values = ValuesFromLogs({log}, example.values);
  // Weights falling with the threshold (a loop that narrows towards its ends), 1e-6 m/V in all.
  for (int j = 0; j < kOperators; ++j) example.values[kWeight0 + j] = 2.1e-7 * std::pow(0.8, j);
  example.refused = example.values;
  example.refused[kM] = 1e-6;  // a pole of 5.5e5 rad/s: 110 RK4 steps per sample, beyond 64
  example.noise_m = 1e-8;
  return example;
}

ModelPtr MakePrandtlIshlinskiiModel() {
  return std::make_shared<ModelFor<PrandtlIshlinskiiModel>>();
}

}  // namespace pzt::identify

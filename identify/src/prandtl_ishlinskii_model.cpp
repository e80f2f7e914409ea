#include "pzt/identify/prandtl_ishlinskii_model.hpp"

#include <limits>
#include <memory>
#include <sstream>

#include <Eigen/Dense>

#include "linear_projection.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/identify/model_cost.hpp"

namespace pzt::identify {

namespace {

using detail::LagResponses;
using detail::ProjectedLeastSquares;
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
    std::vector<bool> free;
    bool operator==(const Asked& o) const {
      return t == o.t && u == o.u && y == o.y && values == o.values && given == o.given &&
             initial == o.initial && hold == o.hold && stability_fraction == o.stability_fraction &&
             free == o.free;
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
                    options.stability_fraction,
                    options.free_parameters};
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
  // The linear terms to solve: the free ones and the non-given ones (a fixed term, e.g. g2 by
  // default, is given). A freed term that was fixed by default arrives given at its default
  // value (0); its projected value is the better start whatever it was, so it is solved too.
  const std::vector<bool>& free = options.free_parameters;
  std::vector<int> solved;
  for (int c = 0; c < kLinear; ++c) {
    const size_t i = size_t(kWeight0 + c);
    if (!given[i] || (i < free.size() && free[i])) solved.push_back(kWeight0 + c);
  }
  // For one lag (m, b at the given k), each term's response alone (a unit value, the others
  // 0; the mechanics are linear, so the output is the responses' sum plus the offset), exact
  // rather than by RK4 (LagResponses), and the given terms' part taken from the target. A lag
  // whose fast pole needs more RK4 steps per sample than the fit allows is refused, as the fit
  // would refuse it.
  const Basis& basis = BasisOf(input, values[kRMax], setup.initial, options.input_hold);
  Eigen::MatrixXd drive(static_cast<Eigen::Index>(n), kLinear);
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < kLinear; ++c) drive(Eigen::Index(i), c) = basis.columns[i][c];
  double longest_s = 0.0;
  for (size_t i = 0; i + 1 < n; ++i) longest_s = std::max(longest_s, log.t_s[i + 1] - log.t_s[i]);
  const Eigen::Map<const Eigen::VectorXd> y(log.y_m.data(), Eigen::Index(n));
  Eigen::MatrixXd response, stacked;  // reused by every candidate
  auto score = [&](double m, double b) {
    Candidate c{m, b, std::numeric_limits<double>::infinity(), {}};
    const double pole = PiezoStage::Pole(m, b, values[kK]);
    if (!(pole > 0) ||
        !(std::ceil(longest_s * pole / options.stability_fraction) <= options.max_substeps))
      return c;
    LagResponses(m, b, values[kK], log.t_s, drive, setup.initial == InitialStateKind::kRest,
                 options.input_hold, &response);
    stacked.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(solved.size()) + 2);
    Eigen::Ref<Eigen::VectorXd> target = stacked.col(stacked.cols() - 1);
    target = y;
    for (int j = 0; j < kLinear; ++j)
      if (std::find(solved.begin(), solved.end(), kWeight0 + j) == solved.end())
        target -= values[size_t(kWeight0 + j)] * response.col(j);
    for (size_t s = 0; s < solved.size(); ++s)
      stacked.col(Eigen::Index(s)) = response.col(solved[s] - kWeight0);
    stacked.col(stacked.cols() - 2).setOnes();  // the offset
    std::vector<bool> nonnegative(solved.size() + 1, false);
    for (size_t s = 0; s < solved.size(); ++s)
      nonnegative[s] = params_[size_t(solved[s])].lower >= 0.0;
    const Eigen::VectorXd w = ProjectedLeastSquares(&stacked, nonnegative, &c.sse);
    if (!std::isfinite(c.sse)) return c;
    for (size_t s = 0; s < solved.size(); ++s) c.linear.push_back(w(Eigen::Index(s)));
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

#pragma once
// Exponential collocation: a method exact on a loop's linear part, for systems that between
// breakpoints are affine in their states apart from one rate-independent memory h = H(u) of a
// memory input u that is itself affine in the states (the hybrid stage loop with a
// reference-driven observer, no limits and a piecewise-constant reference).
//
// On a step of length H from t, the memory along the step is taken as the polynomial of degree
// 4 through its values at t + i H / 4 (i = 0..4). The loop is then an autonomous linear system
// of its linear states z, a constant and the polynomial's Taylor chain, propagated exactly by
// exp(M H); the node values h_1..h_4 solve the collocation conditions h_i = H(u(t + i H / 4))
// by Newton's method with the exact update of hysteresis.hpp. Stiffness costs nothing: the
// fast poles are inside exp(M H), and the steps are limited only by how well a quartic follows
// h. The local error is the difference to the cubic through the nodes 0, 1/4, 1/2 and 1.
//
// Step sizes are the dyadic ladder of exponential_ladder.hpp (one matrix product per new
// size), aligned so that steps tile each segment between breakpoints exactly. Quadrature states
// (integrals of t^k |q| or t^k q^2 of an affine output q, k <= kMaxIndexTimePower: the
// performance indices) are integrated exactly over the quartic through q's node values
// (collocation_polynomial.hpp), split where it changes sign, so that the
// kink of |q| at a zero costs no accuracy (nor, with Jets, the jump of sgn(q) dq/dp); the
// cubic through the nodes 0, 1/4, 1/2 and 1 gives their error. A reversal of u inside a step
// (where the memory's slope jumps) counts as error in proportion to how far u turns back.
//
// The System (integrator.hpp) additionally provides, for this method:
//   bool AffineBetweenBreakpoints() const;   // whether this method applies at all
//   bool IsQuadrature(int i) const;          // state i is a quadrature (does not feed back)
//   Scalar DerivativesWithMemory(double t, Side, const State&, const Scalar& h, State& dy) const;
//                                            // derivatives with the memory given; returns u
//   Scalar QuadratureOutput(double t, Side, const State&) const;  // affine output q
//   QuadraturePowers QuadratureIntegrand(int i) const;  // state i integrates t^time |q|^output
//   Scalar Memory(const Scalar& u) const;    // H(u) from the last anchor
//   const Scalar& MemoryAnchor() const; const Scalar& MemoryInputAnchor() const;
//   Scalar MemorySlope(const Scalar& h, double direction) const;  // dH/du
//   double MemoryScale() const;              // typical |h|, for tolerances

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "pzt/core/collocation_polynomial.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/core/exponential_ladder.hpp"
#include "pzt/core/integrator_base.hpp"

namespace pzt {

template <class Run>
class ExponentialCollocationStepper {
 public:
  using System = typename Run::SystemType;
  using T = typename System::Scalar;
  using State = typename Run::State;
  using Matrix = typename ExponentialLadder<T>::Matrix;
  using Row = Eigen::Matrix<T, 1, Eigen::Dynamic, 1, 1, ExponentialLadder<T>::kMaxSize>;
  static constexpr int kNodes = 5;          // memory values at 0, 1/4, 1/2, 3/4, 1 of the step
  static constexpr int kChain = kNodes;     // Taylor coefficients of the quartic
  static constexpr int kLevels = 30;        // a segment is at most 2^30 units
  static constexpr int kShortestLevel = 2;  // a step has nodes at quarters of it

  ExponentialCollocationStepper(Run& run, const IntegratorOptions& opt) : run_(run), opt_(opt) {
    auto& sys = run.system();
    active_ = sys.ActiveStates();
    for (int i = 0; i < active_; ++i) {
      atol_[i] = opt.absolute_tolerance * sys.ErrorScale(i);
      (sys.IsQuadrature(i) ? quadrature_ : linear_).push_back(i);
    }
    for (int k : quadrature_) {
      const QuadraturePowers powers = sys.QuadratureIntegrand(k);
      if (powers.output < 1 || powers.output > 2 || powers.time < 0 ||
          powers.time > kMaxIndexTimePower)
        throw InvalidArgument("ExponentialCollocation: state " + std::to_string(k) +
                              " integrates t^" + std::to_string(powers.time) + " |q|^" +
                              std::to_string(powers.output) + "; it integrates t^k |q| and " +
                              "t^k q^2 for k <= " + std::to_string(kMaxIndexTimePower) + " only");
      max_time_ = std::max(max_time_, powers.time);
    }
    n_ = static_cast<int>(linear_.size());
    if (n_ > kMaxLinear) throw InvalidArgument("ExponentialCollocation: too many linear states");
    for (int i = 0; i < n_; ++i) {
      scale_[i] = sys.ErrorScale(linear_[i]);
      inverse_scale_[i] = 1.0 / scale_[i];
    }
    size_ = n_ + 1 + kChain;
    h_scale_ = sys.MemoryScale();
    detail::NodeBases(&quartic_, &cubic_);
  }

  IntegrationStats Integrate() {
    auto& sys = run_.system();
    IntegrationStats& stats = run_.stats();
    StartSegment();
    State dy;
    sys.Derivatives(run_.t(), Side::kRight, run_.state(), dy);
    ++stats.derivative_evaluations;
    const double first = detail::InitialStep(sys, run_.state(), dy, run_.span_s(), opt_);
    int level = std::clamp(static_cast<int>(std::floor(std::log2(first / unit_s_))), kShortestLevel,
                           kLevels);
    while (!run_.Done()) {
      if (stats.steps + stats.rejected_steps >= opt_.max_steps)
        return run_.Finish(IntegrationStatus::kStepLimit);
      while (level > kShortestLevel &&
             (position_ % (1L << level) != 0 || position_ + (1L << level) > kEnd ||
              ladder_.step_s(level) > opt_.max_step_s))
        --level;
      const double h = ladder_.step_s(level);
      if (h < opt_.min_step_s) return run_.Finish(IntegrationStatus::kStepTooSmall);
      double err = 0.0;
      if (!TryStep(level, &err)) {
        ++stats.rejected_steps;
        level -= 1;
        if (level < kShortestLevel) return run_.Finish(IntegrationStatus::kStepTooSmall);
        continue;
      }
      if (err > 1.0) {
        // At most two levels at once: a reversal's error is not a power of the step.
        ++stats.rejected_steps;
        level -= std::pow(err, 0.2) / 0.9 > 2.0 ? 2 : 1;
        if (level < kShortestLevel) return run_.Finish(IntegrationStatus::kStepTooSmall);
        continue;
      }
      const long advance = 1L << level;
      const double h_accepted =
          position_ + advance == kEnd ? segment_end_ - run_.t() : ladder_.step_s(level);
      if (level == kShortestLevel && unresolved_reversal_) ++stats.reversals_inside_shortest_steps;
      const auto end = run_.Accept(h_accepted, y_new_, [&](double) { return y_new_; });
      if (end == Run::StepEnd::kDiverged) return run_.Finish(IntegrationStatus::kDiverged);
      position_ += advance;
      have_guess_ = true;
      previous_h_ = h;
      q_start_ = q_end_;
      have_start_output_ = true;
      previous_quarter_change_ = quarter_change_;
      if (end == Run::StepEnd::kRestarted) {
        StartSegment();
        continue;
      }
      // Grow by up to two levels where the error allows (0.9 / 2^k)^5 and the position is
      // aligned for them; the loop above shrinks what does not fit.
      if (err < std::pow(0.9 / 4.0, 5) && position_ % (1L << (level + 2)) == 0)
        level += 2;
      else if (err < std::pow(0.9 / 2.0, 5))
        ++level;
    }
    return run_.Finish(IntegrationStatus::kSuccess);
  }

 private:
  // What a step of one ladder level needs, beyond the ladder's matrices.
  static constexpr int kMaxLinear = ExponentialLadder<T>::kMaxSize - 1 - kChain;
  struct Level {
    bool ready = false;
    // Node values (rows i = 1..4, nodes i / 4) of an output o = o_z z + o_c + o_h h_nodes.
    struct Output {
      T z[4][kMaxLinear], c[4], h[4][kNodes];
    } u, q;
    // End state z(H) = e_zz z + e_c + end_h h_nodes, and its error estimate err_h h_nodes.
    T e_zz[kMaxLinear][kMaxLinear], e_c[kMaxLinear], end_h[kMaxLinear][kNodes],
        err_h[kMaxLinear][kNodes];
  };

  // The generator of the segment starting at run_.t(), by probing the affine derivatives with
  // scaled unit states; a new ladder aligned on the segment.
  void StartSegment() {
    auto& sys = run_.system();
    const double t = run_.t();
    segment_end_ = std::min(sys.NextBreakpoint(t), t + run_.remaining_s());
    unit_s_ = std::ldexp(segment_end_ - t, -kLevels);
    position_ = 0;
    State base = run_.state(), dy;
    for (int i : linear_) base[i] = T(0.0);
    const T u0 = sys.DerivativesWithMemory(t, Side::kRight, base, T(0.0), dy);
    const State dy0 = dy;
    const T q0 = sys.QuadratureOutput(t, Side::kRight, base);
    Matrix m = Matrix::Zero(size_, size_);
    out_u_ = Row::Zero(size_);
    out_q_ = out_u_;
    for (int j = 0; j < n_; ++j) {
      State probe = base;
      probe[linear_[j]] = T(sys.ErrorScale(linear_[j]));
      const T u = sys.DerivativesWithMemory(t, Side::kRight, probe, T(0.0), dy);
      for (int i = 0; i < n_; ++i)
        m(i, j) = (dy[linear_[i]] - dy0[linear_[i]]) / sys.ErrorScale(linear_[i]);
      out_u_(j) = u - u0;
      out_q_(j) = sys.QuadratureOutput(t, Side::kRight, probe) - q0;
    }
    sys.DerivativesWithMemory(t, Side::kRight, base, T(h_scale_), dy);
    for (int i = 0; i < n_; ++i) {
      const double scale = sys.ErrorScale(linear_[i]);
      m(i, n_) = dy0[linear_[i]] / scale;                         // the constant input
      m(i, n_ + 1) = (dy[linear_[i]] - dy0[linear_[i]]) / scale;  // h, in units of h_scale
    }
    for (int k = 0; k + 1 < kChain; ++k) m(n_ + 1 + k, n_ + 2 + k) = T(1.0);
    out_u_(n_) = u0;
    out_q_(n_) = q0;
    // u' = out_u (M w) on the linear rows: u is affine in z, whose rates see h only through
    // its value, so u' at a step's ends is exact from z and h there.
    input_rate_ = out_u_.head(n_) * m.topRows(n_);
    ladder_ = ExponentialLadder<T>(m, n_, unit_s_, kLevels);
    have_start_output_ = false;
    levels_.clear();
    levels_.resize(kLevels + 1);  // null until a step of that level is tried
    have_guess_ = false;
  }

  // Node rows of an output row vector o: o exp(M i H / 4) for i = 1..4, from levels k-2, k-1
  // (and their product) and k.
  void OutputRows(const Row& o, int level, const Eigen::Matrix<T, kNodes, kNodes>& chain,
                  typename Level::Output& out) {
    Row rows[4];
    ladder_.RowTimes(o, level - 2, rows[0]);
    ladder_.RowTimes(o, level - 1, rows[1]);
    ladder_.RowTimes(rows[1], level - 2, rows[2]);
    ladder_.RowTimes(o, level, rows[3]);
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < n_; ++j) out.z[i][j] = rows[i](j);
      out.c[i] = rows[i](n_);
      const auto h = (rows[i].segment(n_ + 1, kChain) * chain).eval();
      for (int j = 0; j < kNodes; ++j) out.h[i][j] = h(j);
    }
  }

  Level& LevelData(int level) {
    if (!levels_[level]) levels_[level].reset(new Level);  // default-initialised, not zeroed
    Level& d = *levels_[level];
    if (d.ready) return d;
    // chain = Taylor coefficients p^(j)(0) / h_scale of the quartic in time, per node value.
    const double h = ladder_.step_s(level);
    Eigen::Matrix<T, kNodes, kNodes> chain, chain_cubic;
    double factorial = 1.0;
    for (int j = 0; j < kNodes; ++j) {
      if (j > 0) factorial *= j;
      const double row_scale = factorial / std::pow(h, j) / h_scale_;
      for (int i = 0; i < kNodes; ++i) {
        chain(j, i) = T(quartic_(j, i) * row_scale);
        chain_cubic(j, i) = T((quartic_(j, i) - cubic_(j, i)) * row_scale);
      }
    }
    OutputRows(out_u_, level, chain, d.u);
    OutputRows(out_q_, level, chain, d.q);
    const Matrix& whole = ladder_.At(level);
    const auto end_h = (whole.block(0, n_ + 1, n_, kChain) * chain).eval();
    const auto err_h = (whole.block(0, n_ + 1, n_, kChain) * chain_cubic).eval();
    for (int i = 0; i < n_; ++i) {
      for (int j = 0; j < n_; ++j) d.e_zz[i][j] = whole(i, j);
      d.e_c[i] = whole(i, n_);
      for (int j = 0; j < kNodes; ++j) {
        d.end_h[i][j] = end_h(i, j);
        d.err_h[i][j] = err_h(i, j);
      }
    }
    d.ready = true;
    return d;
  }

  // One step of the given level from run_.t(); false when the collocation equations fail.
  bool TryStep(int level, double* err_norm) {
    auto& sys = run_.system();
    const State& y = run_.state();
    const Level& d = LevelData(level);
    const double h = ladder_.step_s(level), t = run_.t();
    T z[kMaxLinear];
    for (int i = 0; i < n_; ++i) z[i] = y[linear_[i]] * inverse_scale_[i];
    const T h0 = sys.MemoryAnchor();
    const T u_start = sys.MemoryInputAnchor();
    // u at the nodes = a + G (h_1..h_4).
    T a[4];
    for (int i = 0; i < 4; ++i) {
      a[i] = d.u.c[i] + d.u.h[i][0] * h0;
      for (int j = 0; j < n_; ++j) a[i] += d.u.z[i][j] * z[j];
    }
    // Newton on h_1..h_4, from the previous step's memory continued along its last quarter's
    // slope (or held at h0).
    std::array<T, 4> x;
    for (int i = 0; i < 4; ++i)
      x[i] = have_guess_ ? T(h0 + previous_quarter_change_ * ((i + 1) * h / previous_h_)) : h0;
    T u[kNodes];
    u[0] = u_start;
    // Newton stops at 1e-3 of the absolute tolerance on h: far below the step's own error.
    const double tolerance = 1e-3 * opt_.absolute_tolerance * h_scale_;
    bool converged = false, values_converged = false;
    for (int iteration = 0; iteration < 12 && !converged; ++iteration) {
      std::array<std::array<T, 4>, 4> jacobian;
      std::array<T, 4> residual;
      for (int i = 0; i < 4; ++i) {
        u[i + 1] = a[i];
        for (int j = 0; j < 4; ++j) u[i + 1] += d.u.h[i][j + 1] * x[j];
        const T memory = sys.Memory(u[i + 1]);
        const T slope =
            sys.MemorySlope(memory, ScalarValue(u[i + 1]) >= ScalarValue(u_start) ? 1.0 : -1.0);
        residual[i] = x[i] - memory;
        for (int j = 0; j < 4; ++j) jacobian[i][j] = -slope * d.u.h[i][j + 1];
        jacobian[i][i] += 1.0;
      }
      ++run_.stats().jacobians;
      if (!detail::SolveSmall(jacobian, residual)) return false;
      double change = 0.0;
      for (int i = 0; i < 4; ++i) {
        x[i] -= residual[i];
        change = std::max(change, std::abs(ScalarValue(residual[i])));
      }
      if (!std::isfinite(change)) return false;
      // One more iteration after the values converge carries Jet derivative parts along.
      if (change < tolerance) {
        converged = std::is_arithmetic_v<T> || values_converged;
        values_converged = true;
      }
    }
    if (!converged) return false;
    T nodes[kNodes] = {h0, x[0], x[1], x[2], x[3]};
    for (int i = 0; i < 4; ++i) {
      u[i + 1] = a[i];
      for (int j = 0; j < 4; ++j) u[i + 1] += d.u.h[i][j + 1] * x[j];
    }
    quarter_change_ = x[3] - x[2];
    // The end state, its error estimate, and the quadratures.
    T z_end[kMaxLinear];
    y_new_ = y;
    for (int i = 0; i < active_; ++i) err_[i] = T(0.0);
    for (int i = 0; i < n_; ++i) {
      T end = d.e_c[i], error = T(0.0);
      for (int j = 0; j < n_; ++j) end += d.e_zz[i][j] * z[j];
      for (int j = 0; j < kNodes; ++j) {
        end += d.end_h[i][j] * nodes[j];
        error += d.err_h[i][j] * nodes[j];
      }
      y_new_[linear_[i]] = end * scale_[i];
      err_[linear_[i]] = error * scale_[i];
      z_end[i] = end;
    }
    if (!quadrature_.empty()) {
      T q[kNodes];
      q[0] = have_start_output_ ? q_start_ : sys.QuadratureOutput(t, Side::kRight, y);
      for (int i = 0; i < 4; ++i) {
        q[i + 1] = d.q.c[i];
        for (int j = 0; j < n_; ++j) q[i + 1] += d.q.z[i][j] * z[j];
        for (int j = 0; j < kNodes; ++j) q[i + 1] += d.q.h[i][j] * nodes[j];
      }
      q_end_ = q[kNodes - 1];
      const detail::NodePolynomial<T> fine(quartic_, q), coarse(cubic_, q);
      double breaks[detail::kMaxSignChanges + 2];
      const int pieces = fine.SignPieces(breaks);
      const detail::OutputMoments<T> m_fine = fine.Moments(breaks, pieces, max_time_),
                                     m_coarse = coarse.Moments(breaks, pieces, max_time_, &fine);
      for (int k : quadrature_) {
        const QuadraturePowers powers = sys.QuadratureIntegrand(k);
        const T integral = m_fine.Integral(powers, t, h);
        y_new_[k] = y[k] + integral;
        err_[k] = integral - m_coarse.Integral(powers, t, h);
      }
    }
    double e = detail::ScaledErrorNorm(atol_, opt_.relative_tolerance, y, y_new_, err_, active_);
    // How far u turns back inside the step, at the largest slope the memory can have.
    double lo = ScalarValue(u[0]), hi = lo;
    for (const T& ui : u) {
      lo = std::min(lo, ScalarValue(ui));
      hi = std::max(hi, ScalarValue(ui));
    }
    // The nodes miss an extremum close to a step's end; the cubic Hermite of u through the
    // ends, with the exact rates there, finds it.
    const double u0 = ScalarValue(u[0]), u1 = ScalarValue(u[4]);
    const double rate0 = InputRate(z, h0), rate1 = InputRate(z_end, x[3]);
    if ((rate0 > 0 && rate1 < 0) || (rate0 < 0 && rate1 > 0)) {
      const double th = detail::ReversalFraction(u0, u1, rate0, rate1, h);
      const double extremum = (2 * th * th * th - 3 * th * th + 1) * u0 +
                              (th * th * th - 2 * th * th + th) * h * rate0 +
                              (3 * th * th - 2 * th * th * th) * u1 +
                              (th * th * th - th * th) * h * rate1;
      lo = std::min(lo, extremum);
      hi = std::max(hi, extremum);
    }
    // Less than rounding in u (relative 1e-12 after the exponentials) is no reversal: counted,
    // it would shrink the steps without end where large voltages wobble at rounding level.
    const double turned_back =
        std::max(0.0, (hi - lo) - std::abs(u1 - u0) - 1e-12 * (std::abs(u0) + std::abs(u1)));
    // The memory's slope jumps at a reversal by the difference of its slopes in the two
    // directions (2 beta |h| for Bouc-Wen: the whole slope where h saturates one way), taken at
    // the step's ends.
    double slope_jump = 0.0;
    for (const T& hv : {h0, x[3]})
      slope_jump = std::max(slope_jump, std::abs(ScalarValue(sys.MemorySlope(hv, 1.0)) -
                                                 ScalarValue(sys.MemorySlope(hv, -1.0))));
    // Steps cannot end at the reversal, so at the ladder's shortest step the one inside is
    // taken as it is. Its error, slope_jump times turned_back, exceeds what the tolerance asks
    // only where u turns within a few ns (large voltages ringing fast).
    const double reversal_error = turned_back * slope_jump / (opt_.absolute_tolerance * h_scale_);
    if (level > kShortestLevel)
      e = std::max(e, reversal_error);
    else
      unresolved_reversal_ = reversal_error > 1.0;
    *err_norm = std::isfinite(e) ? e : 1e10;
    return true;
  }

  // du/dt at scaled linear states z and memory h.
  double InputRate(const T* z, const T& h) const {
    double rate =
        ScalarValue(input_rate_(n_)) + ScalarValue(input_rate_(n_ + 1)) * ScalarValue(h) / h_scale_;
    for (int j = 0; j < n_; ++j) rate += ScalarValue(input_rate_(j)) * ScalarValue(z[j]);
    return rate;
  }

  static constexpr long kEnd = 1L << kLevels;
  Run& run_;
  const IntegratorOptions& opt_;
  int active_ = 0, n_ = 0, size_ = 0;
  int max_time_ = 0;  // the highest time power of the quadratures' integrands
  std::vector<int> linear_, quadrature_;
  std::array<double, System::kStates> atol_{};
  double h_scale_ = 1.0, unit_s_ = 0.0, segment_end_ = 0.0;
  long position_ = 0;
  Eigen::Matrix<double, kNodes, kNodes> quartic_, cubic_;
  Row out_u_, out_q_, input_rate_;
  ExponentialLadder<T> ladder_;
  std::vector<std::unique_ptr<Level>> levels_;
  State y_new_, err_;
  double scale_[kMaxLinear], inverse_scale_[kMaxLinear];
  // The quadratures' output at the start of the step, carried over from the last step's end.
  T q_start_ = T(0.0), q_end_ = T(0.0);
  bool have_start_output_ = false;
  bool unresolved_reversal_ = false;  // the last try at the shortest level had one inside
  // The last accepted step: its length and its memory's change over the last quarter.
  bool have_guess_ = false;
  double previous_h_ = 0.0;
  T previous_quarter_change_ = T(0.0), quarter_change_ = T(0.0);
};

struct ExponentialCollocation {
  template <class Run>
  static IntegrationStats Integrate(Run& run, const IntegratorOptions& opt) {
    ExponentialCollocationStepper<Run> stepper(run, opt);
    return stepper.Integrate();
  }
};

}  // namespace pzt

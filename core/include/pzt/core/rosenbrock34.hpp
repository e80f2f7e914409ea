#pragma once
// ROS34PW2 (Rang & Angermann, BIT 45, 2005): a Rosenbrock-W method of order 3 with an
// embedded order-2 solution, four stages, L-stable and stiffly accurate. Each stage solves a
// linear system with I - h gamma J instead of iterating, so the step size is set by accuracy,
// not by the loop's fast poles as for the explicit methods.
//
// J is the Jacobian of the values, by forward differences of the system's derivatives. A
// W-method keeps its order whatever matrix stands in for the exact Jacobian, which is what
// makes one code right for double and ceres::Jet: for a Jet run the derivative parts follow
// the same linear stage equations with the same real matrix (the sensitivity equations' own
// Jacobian, without the second derivatives the exact Jacobian of the combined system would
// have), and the error of the derivative parts is controlled as for the explicit methods.
// The same property lets J be kept over many steps; it is refreshed after a rejected step,
// after a restart at a breakpoint and every kJacobianRefreshSteps accepted steps, since the
// hysteresis slopes in it change along the path.
//
// Non-autonomous systems: a W-method is applied to (y, t) with a zero t-column in W, so no
// time derivative of f is needed. Dense output is the cubic Hermite interpolant (order 3).

#include <Eigen/Core>
#include <Eigen/LU>

#include "pzt/core/integrator_base.hpp"

namespace pzt {

namespace detail {

// The method's matrices and stage vectors for one run.
template <class System>
class Rosenbrock34Stepper {
 public:
  using State = typename System::State;
  using Scalar = typename System::Scalar;
  static constexpr int kStates = System::kStates;
  static constexpr int kParts = kScalarParts<Scalar>;
  static constexpr int kJacobianRefreshSteps = 16;

  Rosenbrock34Stepper(System& sys, const IntegratorOptions& opt)
      : sys_(sys), opt_(opt), n_(sys.ActiveStates()) {
    for (int i = 0; i < n_; ++i) atol_[i] = opt.absolute_tolerance * sys.ErrorScale(i);
    J_.setZero();
    for (Parts* p : {&f_, &k1_, &k2_, &k3_, &k4_, &rhs_}) p->setZero();
  }

  template <class Run>
  IntegrationStats Integrate(Run& run) {
    State& y = run.state();
    const double t0 = run.t();
    IntegrationStats& stats = run.stats();
    State f0, f1, fs, ys = y, ynew = y, err = y, ydense = y, scratch = y;
    double u0 = sys_.Derivatives(t0, Side::kRight, y, f0);
    ++stats.derivative_evaluations;
    double h = detail::InitialStep(sys_, y, f0, run.span_s(), opt_);
    double input_rate_start =
        detail::MemoryInputRate(sys_, t0, y, f0, u0, 1e-4 * std::max(h, 1e-12), scratch);
    bool need_jacobian = true, shortened_at_reversal = false, last_rejected = false;
    double lu_h = -1.0;  // step size of the current factorisation
    Parts g = Parts::Zero();

    while (!run.Done()) {
      bool hits_breakpoint;
      IntegrationStatus stop;
      if (!run.BeginStep(opt_, &h, &hits_breakpoint, &stop)) return run.Finish(stop);
      const double t = run.t();
      if (need_jacobian) {
        EvaluateJacobian(t, y, f0, stats);
        need_jacobian = false;
        lu_h = -1.0;
      }
      if (h != lu_h) {
        lu_.compute(Matrix::Identity() - (h * kGamma) * J_);
        lu_h = h;
      }
      const Side end_side = hits_breakpoint ? Side::kLeft : Side::kRight;
      SolveStage(h, f0, nullptr, k1_);
      AddParts(y, a21 * k1_, n_, ys);
      sys_.Derivatives(t + c2 * h, Side::kRight, ys, fs);
      g = g21 * k1_;
      SolveStage(h, fs, &g, k2_);
      AddParts(y, a31 * k1_ + a32 * k2_, n_, ys);
      sys_.Derivatives(t + c3 * h, Side::kRight, ys, fs);
      g = g31 * k1_ + g32 * k2_;
      SolveStage(h, fs, &g, k3_);
      AddParts(y, k3_, n_, ys);
      sys_.Derivatives(t + h, end_side, ys, fs);
      g = g41 * k1_ + g42 * k2_ + g43 * k3_;
      SolveStage(h, fs, &g, k4_);
      stats.derivative_evaluations += 3;
      AddParts(y, b1 * k1_ + b2 * k2_ + b3 * k3_ + b4 * k4_, n_, ynew);
      rhs_ = lu_.solve((b1 - bhat1) * k1_ + (b2 - bhat2) * k2_ + (b3 - bhat3) * k3_ +
                       (b4 - bhat4) * k4_);
      for (int i = 0; i < n_; ++i)
        for (int p = 0; p < kParts; ++p) SetScalarPart(err[i], p, rhs_(i, p));
      double err_norm = detail::ScaledErrorNorm(atol_, opt_.relative_tolerance, y, ynew, err, n_);
      if (!std::isfinite(err_norm)) err_norm = 1e10;
      if (err_norm > 1.0) {
        shortened_at_reversal = false;
        h *= std::max(0.2, 0.9 * std::pow(err_norm, -1.0 / 3.0));
        last_rejected = true;
        if (steps_with_jacobian_ > 0) need_jacobian = true;  // perhaps J went stale
        ++stats.rejected_steps;
        continue;
      }
      const double u1 = sys_.Derivatives(t + h, end_side, ynew, f1);
      ++stats.derivative_evaluations;
      const double input_rate_end =
          detail::MemoryInputRate(sys_, t + h, ynew, f1, u1, -1e-4 * h, scratch);
      if (!shortened_at_reversal && input_rate_start * input_rate_end < 0) {
        const double th = detail::ReversalFraction(u0, u1, input_rate_start, input_rate_end, h);
        if (th > 1e-3 && th < 1.0 - 1e-3) {
          h *= th;
          shortened_at_reversal = true;
          ++stats.reversals;
          continue;
        }
      }
      double h_new =
          h * std::clamp(0.9 * std::pow(std::max(err_norm, 1e-10), -1.0 / 3.0), 0.2, 6.0);
      if (last_rejected) h_new = std::min(h_new, h);
      last_rejected = false;
      auto dense = [&](double t_out) {
        const double th = (t_out - t) / h, th2 = th * th, th3 = th2 * th;
        const double w0 = 2 * th3 - 3 * th2 + 1, w1 = -2 * th3 + 3 * th2;
        const double v0 = h * (th3 - 2 * th2 + th), v1 = h * (th3 - th2);
        for (int i = 0; i < n_; ++i) ydense[i] = w0 * y[i] + w1 * ynew[i] + v0 * f0[i] + v1 * f1[i];
        return ydense;
      };
      const auto end = run.Accept(h, ynew, dense);
      if (end == Run::StepEnd::kDiverged) return run.Finish(IntegrationStatus::kDiverged);
      f0 = f1;
      u0 = u1;
      input_rate_start = shortened_at_reversal ? 0.0 : input_rate_end;
      if (end == Run::StepEnd::kRestarted) {
        u0 = sys_.Derivatives(run.t(), Side::kRight, y, f0);  // inputs may jump
        ++stats.derivative_evaluations;
        input_rate_start =
            detail::MemoryInputRate(sys_, run.t(), y, f0, u0, 1e-4 * std::max(h, 1e-12), scratch);
        need_jacobian = true;
      }
      if (++steps_with_jacobian_ >= kJacobianRefreshSteps) need_jacobian = true;
      h = h_new;
      shortened_at_reversal = false;
    }
    return run.Finish(IntegrationStatus::kSuccess);
  }

 private:
  // States by rows, scalar parts by columns. Fixed sizes: the rows of inactive states stay
  // zero (their Jacobian rows and columns too), so they do not move.
  using Parts = Eigen::Matrix<double, kStates, kParts>;
  using Matrix = Eigen::Matrix<double, kStates, kStates>;

  // Coefficients in the form (I - h gamma J) k_i = h f(t + c_i h, y + sum a_ij k_j)
  // + h J sum g_ij k_j, y1 = y + sum b_i k_i (Hairer & Wanner, Solving ODEs II, IV.7).
  static constexpr double kGamma = 4.3586652150845900e-01;
  static constexpr double a21 = 8.7173304301691801e-01;
  static constexpr double a31 = 8.4457060015369423e-01, a32 = -1.1299064236484185e-01;
  static constexpr double c2 = a21, c3 = a31 + a32;  // a4 = (0, 0, 1), c4 = 1
  static constexpr double g21 = -8.7173304301691801e-01;
  static constexpr double g31 = -9.0338057013044082e-01, g32 = 5.4180672388095326e-02;
  static constexpr double g41 = 2.4212380706095346e-01, g42 = -1.2232505839045147e+00,
                          g43 = 5.4526025533510214e-01;
  static constexpr double b1 = 2.4212380706095346e-01, b2 = -1.2232505839045147e+00,
                          b3 = 1.5452602553351020e+00, b4 = kGamma;
  static constexpr double bhat1 = 3.7810903145819369e-01, bhat2 = -9.6042292212423178e-02,
                          bhat3 = 0.5, bhat4 = 2.1793326075422950e-01;

  static void ToParts(const State& s, int n, Parts& out) {
    for (int i = 0; i < n; ++i)
      for (int p = 0; p < kParts; ++p) out(i, p) = ScalarPart(s[i], p);
  }
  // out = base + increment, part by part.
  static void AddParts(const State& base, const Parts& increment, int n, State& out) {
    for (int i = 0; i < n; ++i)
      for (int p = 0; p < kParts; ++p)
        SetScalarPart(out[i], p, ScalarPart(base[i], p) + increment(i, p));
  }

  // Forward differences of the values at (t, y), where the derivatives are dy.
  // States whose error is not controlled (an infinite error scale: the quadratures of indices
  // that do not steer the steps) are integrated explicitly: their rows and columns of J stay
  // zero (a W-method keeps its order whatever matrix stands in for J), so they do not enter
  // the others' linear algebra.
  void EvaluateJacobian(double t, const State& y, const State& dy, IntegrationStats& stats) {
    State y_shift = y, dy_shift;
    for (int j = 0; j < n_; ++j) {
      if (!std::isfinite(sys_.ErrorScale(j))) continue;
      const double delta = 1e-8 * std::max(std::abs(ScalarValue(y[j])), sys_.ErrorScale(j));
      y_shift[j] = y[j] + delta;
      sys_.Derivatives(t, Side::kRight, y_shift, dy_shift);
      ++stats.derivative_evaluations;
      for (int i = 0; i < n_; ++i)
        if (std::isfinite(sys_.ErrorScale(i)))
          J_(i, j) = (ScalarValue(dy_shift[i]) - ScalarValue(dy[i])) / delta;
      y_shift[j] = y[j];
    }
    ++stats.jacobians;
    steps_with_jacobian_ = 0;
  }

  // k = (I - h gamma J)^-1 (h f + h J g), the stage equation for increments f and g.
  void SolveStage(double h, const State& f, const Parts* g, Parts& k) {
    ToParts(f, n_, f_);
    rhs_ = h * f_;
    if (g) rhs_.noalias() += h * (J_ * *g);
    k = lu_.solve(rhs_);
  }

  System& sys_;
  const IntegratorOptions& opt_;
  int n_;
  std::array<double, kStates> atol_{};
  Matrix J_;
  Eigen::PartialPivLU<Matrix> lu_;
  Parts f_, k1_, k2_, k3_, k4_, rhs_;
  int steps_with_jacobian_ = 0;
};

}  // namespace detail

struct Rosenbrock34 {
  template <class Run>
  static IntegrationStats Integrate(Run& run, const IntegratorOptions& opt) {
    detail::Rosenbrock34Stepper<typename Run::SystemType> stepper(run.system(), opt);
    return stepper.Integrate(run);
  }
};

}  // namespace pzt

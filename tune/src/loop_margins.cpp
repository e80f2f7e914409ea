#include "pzt/tune/loop_margins.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>

#include "pzt/core/hysteresis.hpp"
#include "pzt/core/stage_hysteresis.hpp"

namespace pzt::tune {

namespace {

using Complex = std::complex<double>;

// The perturbation equations of the loop at u_ref = 0 (stage_loop.hpp with r = r' = 0, the
// hysteresis terms replaced by their slopes): derivatives of the states and the controller's
// applied voltage for a state z and a plant input u_in. Linear in (z, u_in), so the matrices
// are its values at unit vectors.
class Perturbation {
 public:
  Perturbation(const LoopSpec<double>& spec, double plant_slope, double observer_slope)
      : spec_(spec), plant_slope_(plant_slope), observer_slope_(observer_slope) {
    const auto& c = spec.controller;
    size_ = kFixed;
    if (c.UsesPid() && spec.gains.ki != 0.0) integral_ = size_++;
    if (c.UsesPid() && c.derivative_filter_s > 0) filter_ = size_++;
    if (c.SlewLimited()) amplifier_ = size_++;
  }
  int size() const { return size_; }

  double Evaluate(const Eigen::VectorXd& z, double u_in, Eigen::VectorXd* dz) const {
    const auto& c = spec_.controller;
    const auto& plant = spec_.plant;
    const auto& model = spec_.model;
    const PidGains& g = spec_.gains;
    const Eigen::Vector3d& L = spec_.observer_gain;
    const double inv_d = 1.0 / model.d_m_per_V;
    const double e = -z[kX] * inv_d;
    const double derivative = filter_ >= 0 ? (e - z[filter_]) / c.derivative_filter_s
                                           : -z[kV] * inv_d;  // on error = on measurement here
    double pid = 0.0;
    if (c.UsesPid()) pid = g.kp * e + (integral_ >= 0 ? z[integral_] : 0.0) + g.kd * derivative;
    const double ff = c.UsesFeedforward() ? inv_d : 0.0;
    const double q = z[kObserverH];  // hhat (reference drive) or its correction (applied drive)
    double u = 0.0, u_cmd = 0.0, u_obs = 0.0, hhat = 0.0;
    if (c.observer_drive == ObserverDrive::kReference) {
      hhat = q;
      u_cmd = ff * hhat + pid;
      u = amplifier_ >= 0 ? z[amplifier_] : u_cmd;
    } else if (amplifier_ >= 0) {
      u = u_obs = z[amplifier_];
      hhat = observer_slope_ * u_obs + q;
      u_cmd = ff * hhat + pid;
    } else {
      // u = ff (s_obs u + q) + pid: the algebraic loop through the observer, solved.
      u = u_cmd = (ff * q + pid) / (1.0 - ff * observer_slope_);
      u_obs = u;
      hhat = observer_slope_ * u_obs + q;
    }
    dz->setZero(size_);
    const double innovation = z[kX] - z[kXhat];
    (*dz)[kX] = z[kV];
    (*dz)[kV] = plant.k_N_per_m / plant.m_kg * ((plant.d_m_per_V - plant_slope_) * u_in - z[kX]) -
                plant.b_Ns_per_m / plant.m_kg * z[kV];
    (*dz)[kXhat] = z[kVhat] + L[0] * innovation;
    (*dz)[kVhat] = StageMotion<double>(model).Acceleration(z[kXhat], z[kVhat], u_obs, hhat) +
                   L[1] * innovation;
    // A PI model's hhat is its inverse operator of the reference, held here (u_ref = 0): no
    // perturbation reaches it; decaying, it does not count as a pole at 0.
    (*dz)[kObserverH] = model.play ? -q : L[2] * innovation;
    if (integral_ >= 0) (*dz)[integral_] = g.ki * e;
    if (filter_ >= 0) (*dz)[filter_] = (e - z[filter_]) / c.derivative_filter_s;
    if (amplifier_ >= 0) (*dz)[amplifier_] = (u_cmd - z[amplifier_]) / c.slew_tracking_s;
    return u;
  }

 private:
  enum { kX, kV, kXhat, kVhat, kObserverH, kFixed };
  const LoopSpec<double>& spec_;
  double plant_slope_, observer_slope_;
  int size_ = kFixed, integral_ = -1, filter_ = -1, amplifier_ = -1;
};

// Bisection on log w for a sign change of f between w_lo and w_hi.
double Bisect(const std::function<double(double)>& f, double w_lo, double w_hi) {
  double lo = std::log(w_lo), hi = std::log(w_hi);
  const bool lo_negative = f(w_lo) < 0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    ((f(std::exp(mid)) < 0) == lo_negative ? lo : hi) = mid;
  }
  return std::exp(0.5 * (lo + hi));
}

// Golden-section search for the maximum of f on [w_lo, w_hi] (log scale).
double GoldenMaximum(const std::function<double(double)>& f, double w_lo, double w_hi) {
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = std::log(w_lo), b = std::log(w_hi);
  double c = b - r * (b - a), d = a + r * (b - a);
  double fc = f(std::exp(c)), fd = f(std::exp(d));
  for (int i = 0; i < 60; ++i) {
    if (fc > fd) {
      b = d, d = c, fd = fc;
      c = b - r * (b - a), fc = f(std::exp(c));
    } else {
      a = c, c = d, fc = fd;
      d = a + r * (b - a), fd = f(std::exp(d));
    }
  }
  return std::exp(0.5 * (a + b));
}

// 180 deg + arg L wrapped into (-180, 180].
double PhaseMarginDeg(Complex l) {
  double pm = 180.0 + std::arg(l) * 180.0 / M_PI;
  if (pm > 180.0) pm -= 360.0;
  return pm;
}

}  // namespace

double LoopMargins::gain_margin_dB() const { return 20.0 * std::log10(gain_margin); }

Complex LinearLoop::ReturnRatio(double w) const {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXcd m = Complex(0.0, w) * Eigen::MatrixXcd::Identity(n, n) - A.cast<Complex>();
  const Eigen::VectorXcd x = m.partialPivLu().solve(B.cast<Complex>());
  return -((C.cast<Complex>() * x)(0) + D);
}

bool LinearLoop::ClosedLoopStable() const {
  // u_in = u_out closes the loop: u = C z / (1 - D).
  const Eigen::MatrixXd closed = A + B * C / (1.0 - D);
  const Eigen::VectorXcd eigenvalues = closed.eigenvalues();
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i)
    if (!(eigenvalues[i].real() < 0.0)) return false;
  return true;
}

LinearLoop LineariseLoop(const LoopSpec<double>& spec, double plant_slope_m_per_V,
                         double observer_slope_m_per_V) {
  const Perturbation p(spec, plant_slope_m_per_V, observer_slope_m_per_V);
  const int n = p.size();
  LinearLoop loop;
  loop.A.resize(n, n);
  loop.C.resize(n);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n), dz;
  for (int i = 0; i < n; ++i) {
    z.setZero();
    z[i] = 1.0;
    loop.C[i] = p.Evaluate(z, 0.0, &dz);
    loop.A.col(i) = dz;
  }
  z.setZero();
  loop.D = p.Evaluate(z, 1.0, &dz);
  loop.B = dz;
  return loop;
}

LoopMargins ComputeMargins(const LinearLoop& loop) {
  return MarginsOfResponse([&](double w) { return loop.ReturnRatio(w); }, 1e-2, 1e7,
                           loop.ClosedLoopStable());
}

LoopMargins MarginsOfResponse(const std::function<Complex(double)>& return_ratio, double w_lo,
                              double w_hi, bool closed_loop_stable) {
  constexpr int kPerDecade = 40;
  const double decades = std::log10(w_hi / w_lo);
  const int points = std::max(2, static_cast<int>(std::ceil(decades * kPerDecade)) + 1);
  std::vector<double> w(points);
  std::vector<Complex> l(points);
  for (int i = 0; i < points; ++i) {
    w[i] = i + 1 == points ? w_hi : w_lo * std::pow(10.0, static_cast<double>(i) / kPerDecade);
    l[i] = return_ratio(w[i]);
  }
  const auto magnitude_log = [&](double f) { return std::log(std::abs(return_ratio(f))); };
  const auto imaginary = [&](double f) { return return_ratio(f).imag(); };
  const auto sensitivity = [&](double f) { return 1.0 / std::abs(1.0 + return_ratio(f)); };
  const auto complementary = [&](double f) {
    const Complex r = return_ratio(f);
    return std::abs(r / (1.0 + r));
  };
  LoopMargins m;
  m.closed_loop_stable = closed_loop_stable;
  std::vector<double> s(points), t(points);
  for (int i = 0; i < points; ++i) {
    s[i] = 1.0 / std::abs(1.0 + l[i]);
    t[i] = std::abs(l[i]) * s[i];
  }
  const size_t peak = std::max_element(s.begin(), s.end()) - s.begin();
  const double t0 = t[0], half_power = t0 / std::sqrt(2.0);
  bool bandwidth_found = false;
  for (int i = 0; i + 1 < points; ++i) {
    if ((std::abs(l[i]) - 1.0) * (std::abs(l[i + 1]) - 1.0) < 0) {
      const double wc = Bisect(magnitude_log, w[i], w[i + 1]);
      const double pm = PhaseMarginDeg(return_ratio(wc));
      if (!(pm >= m.phase_margin_deg)) m.phase_margin_deg = pm, m.gain_crossover_rad_per_s = wc;
    }
    if (l[i].imag() * l[i + 1].imag() < 0) {
      const double wp = Bisect(imaginary, w[i], w[i + 1]);
      const Complex at = return_ratio(wp);
      if (at.real() < 0 && 1.0 / std::abs(at) < m.gain_margin)
        m.gain_margin = 1.0 / std::abs(at), m.phase_crossover_rad_per_s = wp;
    }
    if (!bandwidth_found && t0 > 0 && t[i + 1] < half_power) {
      const auto below = [&](double f) { return complementary(f) - half_power; };
      m.bandwidth_rad_per_s = Bisect(below, w[i], w[i + 1]);
      bandwidth_found = true;
    }
  }
  // A discrete loop's phase may reach -180 deg exactly at pi / Ts (L real there).
  if (l.back().real() < 0 && std::abs(l.back().imag()) <= 1e-12 * std::abs(l.back()) &&
      1.0 / std::abs(l.back()) < m.gain_margin)
    m.gain_margin = 1.0 / std::abs(l.back()), m.phase_crossover_rad_per_s = w.back();
  if (t0 <= 0) m.bandwidth_rad_per_s = std::numeric_limits<double>::quiet_NaN();
  const double w_peak = GoldenMaximum(sensitivity, w[peak > 0 ? peak - 1 : 0],
                                      w[std::min<size_t>(peak + 1, points - 1)]);
  // The supremum includes w -> infinity, where S -> 1.
  m.sensitivity_peak = std::max({1.0, sensitivity(w_peak), s[peak]});
  m.sensitivity_peak_rad_per_s = w_peak;
  if (!m.closed_loop_stable) m.sensitivity_peak = std::numeric_limits<double>::infinity();
  return m;
}

LoopMargins Worse(const LoopMargins& a, const LoopMargins& b) {
  LoopMargins w = a;
  if (b.gain_margin < a.gain_margin)
    w.gain_margin = b.gain_margin, w.phase_crossover_rad_per_s = b.phase_crossover_rad_per_s;
  if (b.phase_margin_deg < a.phase_margin_deg)
    w.phase_margin_deg = b.phase_margin_deg,
    w.gain_crossover_rad_per_s = b.gain_crossover_rad_per_s;
  if (b.sensitivity_peak > a.sensitivity_peak)
    w.sensitivity_peak = b.sensitivity_peak,
    w.sensitivity_peak_rad_per_s = b.sensitivity_peak_rad_per_s;
  if (b.bandwidth_rad_per_s < a.bandwidth_rad_per_s) w.bandwidth_rad_per_s = b.bandwidth_rad_per_s;
  w.closed_loop_stable = a.closed_loop_stable && b.closed_loop_stable;
  w.saturated = a.saturated || b.saturated;
  w.branch = a.branch == b.branch ? a.branch : "worst of " + a.branch + " and " + b.branch;
  return w;
}

LoopMargins MarginsAt(const LoopSpec<double>& spec, const OperatingPoint& point,
                      std::vector<LoopMargins>* branches) {
  const auto plant = HysteresisCoefficients<double>::FromStage(spec.plant);
  const auto model = HysteresisCoefficients<double>::FromStage(spec.model);
  const auto& c = spec.controller;
  const double tol = 1e-9 * std::max(1.0, std::abs(point.u_V));
  const bool saturated =
      c.Saturates() && (point.u_V >= c.u_max_V - tol || point.u_V <= c.u_min_V + tol);
  LoopMargins worst;
  if (branches) branches->clear();
  for (const double sign : {1.0, -1.0}) {
    const double plant_slope = PlantHysteresisSlope(spec.plant, plant, point.h_m, sign);
    LoopMargins m = ComputeMargins(
        LineariseLoop(spec, plant_slope, HysteresisSlope(model, point.hhat_m, sign)));
    m.plant_slope = plant_slope;
    m.saturated = saturated;
    m.branch = sign > 0 ? "rising" : "falling";
    if (branches) branches->push_back(m);
    worst = sign > 0 ? m : Worse(worst, m);
  }
  return worst;
}

}  // namespace pzt::tune

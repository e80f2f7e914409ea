#include "pzt/tune/sampled_margins.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <map>

#include "pzt/core/errors.hpp"

namespace pzt::tune {

namespace {

using Complex = std::complex<double>;

// Samples at most: a memory of 1 s at Ts = 1e-5.
constexpr size_t kMaxMemorySamples = 1u << 17;

}  // namespace

Complex SampledLoopResponse::Controller(double w) const {
  const Complex step = std::exp(Complex(0.0, -w * sample_time_s));  // z^-1
  Complex sum = 0.0, power = 1.0;
  for (double h : impulse_V_per_m) {
    sum += h * power;
    power *= step;
  }
  return sum + integral_V_per_m / (1.0 - step);
}

Complex SampledLoopResponse::Plant(double w) const {
  const Complex z = std::exp(Complex(0.0, w * sample_time_s));
  const Eigen::Matrix2cd m = z * Eigen::Matrix2cd::Identity() - phi.cast<Complex>();
  const Eigen::Vector2cd x = m.partialPivLu().solve(gamma.cast<Complex>());
  return x(0);
}

Complex SampledLoopResponse::ReturnRatio(double w) const { return -Controller(w) * Plant(w); }

double SampledLoopResponse::nyquist_rad_per_s() const { return M_PI / sample_time_s; }

SampledLoopResponse LineariseSampledLoop(const StageParams& plant, double plant_slope_m_per_V,
                                         const LawMaker& make_law, double u_ref_V, double y_m,
                                         double sample_time_s, double du_sign, double settle_s,
                                         double memory_s) {
  if (!(sample_time_s > 0 && std::isfinite(sample_time_s)))
    ThrowViolation("LineariseSampledLoop sample_time_s", sample_time_s, "finite and > 0");
  SampledLoopResponse r;
  r.sample_time_s = sample_time_s;
  // The stage over one held sample, exactly: exp of the augmented [A B; 0 0] Ts.
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  a(0, 1) = 1.0;
  a(1, 0) = -plant.k_N_per_m / plant.m_kg;
  a(1, 1) = -plant.b_Ns_per_m / plant.m_kg;
  a(1, 2) = plant.k_N_per_m / plant.m_kg * (plant.d_m_per_V - plant_slope_m_per_V);
  const Eigen::Matrix3d e = (a * sample_time_s).exp();
  r.phi = e.topLeftCorner<2, 2>();
  r.gamma = e.topRightCorner<2, 1>();

  const size_t settle = static_cast<size_t>(std::ceil(settle_s / sample_time_s));
  const size_t memory = std::clamp<size_t>(static_cast<size_t>(std::ceil(memory_s / sample_time_s)),
                                           64, kMaxMemorySamples);
  SampledController base = make_law(), perturbed = make_law();
  for (size_t k = 0; k < settle; ++k) {
    const double t = k * sample_time_s;
    base(t, u_ref_V, y_m);
    perturbed(t, u_ref_V, y_m);
  }
  // Small against the signals, large against rounding: 1e-4 of the displacement.
  const double delta = (du_sign >= 0 ? 1.0 : -1.0) * 1e-4 * std::max(std::abs(y_m), 1e-9);
  std::vector<double> h(memory);
  r.u_min_V = std::numeric_limits<double>::infinity();
  r.u_max_V = -r.u_min_V;
  for (size_t n = 0; n < memory; ++n) {
    const double t = (settle + n) * sample_time_s;
    const double u = base(t, u_ref_V, y_m);
    h[n] = (perturbed(t, u_ref_V, y_m + (n == 0 ? delta : 0.0)) - u) / delta;
    r.u_min_V = std::min(r.u_min_V, u);
    r.u_max_V = std::max(r.u_max_V, u);
  }
  // An integral leaves a constant; anything else has decayed over the memory.
  const double largest = std::abs(*std::max_element(
      h.begin(), h.end(), [](double x, double y) { return std::abs(x) < std::abs(y); }));
  r.integral_V_per_m = std::abs(h.back()) > 1e-9 * largest ? h.back() : 0.0;
  for (double& v : h) v -= r.integral_V_per_m;
  r.impulse_V_per_m = std::move(h);
  return r;
}

namespace {

// The winding number of 1 + L around 0 along the unit circle, counter-clockwise, indented
// outwards around z = 1 when L has the integrator's pole there (so that the pole counts as
// inside): zero when every closed-loop pole lies inside the unit circle. By conjugate
// symmetry the arc from w_lo to pi / Ts is walked once and counted twice.
int Winding(const std::function<Complex(double)>& return_ratio, bool integral, double w_lo,
            double w_hi) {
  const auto f = [&](double w) { return 1.0 + return_ratio(w); };
  double change = 0.0;
  // Steps in log w, halved where the phase moves by more than a quarter turn.
  std::function<void(double, double, Complex, Complex, int)> walk =
      [&](double a, double b, Complex fa, Complex fb, int depth) {
        const double d = std::arg(fb / fa);
        if (std::abs(d) > M_PI / 4 && depth < 30) {
          const double mid = std::sqrt(a * b);
          const Complex fm = f(mid);
          walk(a, mid, fa, fm, depth + 1);
          walk(mid, b, fm, fb, depth + 1);
          return;
        }
        change += d;
      };
  const int points = static_cast<int>(std::ceil(std::log10(w_hi / w_lo) * 40)) + 1;
  double w_prev = w_lo;
  Complex f_prev = f(w_lo);
  for (int i = 1; i < points; ++i) {
    const double w = i + 1 == points ? w_hi : w_lo * std::pow(10.0, static_cast<double>(i) / 40.0);
    const Complex fw = f(w);
    walk(w_prev, w, f_prev, fw, 0);
    w_prev = w, f_prev = fw;
  }
  // Around z = 1 the integrator's L ~ K / (z - 1) turns by -pi (half a turn clockwise).
  const double detour = integral ? -M_PI : 0.0;
  return static_cast<int>(std::lround((2.0 * change + detour) / (2.0 * M_PI)));
}

}  // namespace

LoopMargins ComputeSampledMargins(const SampledLoopResponse& loop) {
  constexpr double kLowest_rad_per_s = 1e-2;
  // The winding walks the grid the margins start from: each L(w) is computed once (an
  // evaluation costs the impulse response's length).
  std::map<double, Complex> known;
  const std::function<Complex(double)> cached = [&](double w) {
    const auto it = known.find(w);
    return it != known.end() ? it->second : known.emplace(w, loop.ReturnRatio(w)).first->second;
  };
  const double w_hi = loop.nyquist_rad_per_s();
  const bool stable = Winding(cached, loop.integral_V_per_m != 0.0, kLowest_rad_per_s, w_hi) == 0;
  return MarginsOfResponse(cached, kLowest_rad_per_s, w_hi, stable);
}

}  // namespace pzt::tune

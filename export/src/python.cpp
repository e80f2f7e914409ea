// The python export: the discrete controller C and the stage's linearisation G as numbers and
// as scipy.signal dlti objects (when scipy is installed), for python-control and scipy users.

#include <sstream>
#include <vector>

#include <unsupported/Eigen/MatrixFunctions>

#include "pzt/core/stage.hpp"
#include "render.hpp"

namespace pzt::render {

namespace {

using Poly = std::vector<double>;  // coefficients, highest power of z first

Poly Multiply(const Poly& a, const Poly& b) {
  Poly c(a.size() + b.size() - 1, 0.0);
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  return c;
}

Poly Add(Poly a, Poly b) {
  if (a.size() < b.size()) a.swap(b);
  for (size_t i = 0; i < b.size(); ++i) a[a.size() - b.size() + i] += b[i];
  return a;
}

std::string List(const Poly& p) {
  std::string out = "[";
  for (size_t i = 0; i < p.size(); ++i) out += (i ? ", " : "") + Num(p[i]);
  return out + "]";
}

}  // namespace

std::string Python(const ExportSpec& s) {
  const auto& d = s.design;
  const double f = ErrorFactor(s);
  const std::string u = UnitName(s);
  const bool on_error = d.controller.derivative_on == DerivativeOn::kError;
  // C_pi = kp + (i_c0 z + i_c1) / (z - 1), C_d = (d_b0 z + d_b1) / (z - d_a1), per unit.
  const Poly pi_num = Add(Multiply({d.pid.kp / f}, {1.0, -1.0}), {d.pid.i_c0 / f, d.pid.i_c1 / f});
  const Poly pi_den = {1.0, -1.0};
  const Poly d_num = {d.pid.d_b0 / f, d.pid.d_b1 / f}, d_den = {1.0, -d.pid.d_a1};
  const Poly c_num = on_error ? Add(Multiply(pi_num, d_den), Multiply(d_num, pi_den)) : pi_num;
  const Poly c_den = on_error ? Multiply(pi_den, d_den) : pi_den;
  // The stage linearised at rest, zero-order hold at Ts (as the matlab export's G).
  const StageMotion<double> motion(d.model);
  const double ts = d.discretization.sample_time_s;
  Eigen::Matrix3d aug = Eigen::Matrix3d::Zero();
  aug(0, 1) = 1.0;
  aug(1, 0) = -motion.k_over_m;
  aug(1, 1) = -motion.b_over_m;
  aug(1, 2) = motion.k_over_m * d.model.d_m_per_V * (1 - d.model.alpha);
  const Eigen::Matrix3d e = (aug * ts).exp();
  std::ostringstream o;
  o << "# " << Marker(s, "python") << "\n"
    << "\"\"\"Discrete controller from " << s.source << " (pzt export).\n\n"
    << "Error e = r - y in " << u << ", output in V. C is the discrete PID pzt runs, G the stage\n"
    << "linearised at rest (hysteresis slope alpha d) with a zero-order hold at Ts; with scipy\n"
    << "installed both are scipy.signal.dlti objects (C_pid, C_plant: (num, den) and (A, B, C,\n"
    << "D) for python-control's tf / ss with dt=Ts). The whole law, observer included, is in\n"
    << "the json export; the anti-windup rule is `anti_windup_law`.\n\"\"\"\n\n"
    << "d_m_per_V = " << Num(d.model.d_m_per_V) << "  # the d of the unit conversion\n"
    << "Ts = " << Num(ts) << "  # s\n"
    << "Kp = " << Num(d.gains.kp / f) << "  # V/" << u << "\n"
    << "Ki = " << Num(d.gains.ki / f) << "  # V/(" << u << " s)\n"
    << "Kd = " << Num(d.gains.kd / f) << "  # V s/" << u << "\n"
    << "Tf = " << Num(d.derivative_filter_s) << "  # s, derivative filter\n"
    << "u_limits = (" << Num(d.controller.u_min_V) << ", " << Num(d.controller.u_max_V)
    << ")  # V, the total command is clamped here\n"
    << "anti_windup = \"" << AntiWindupName(d.controller.anti_windup) << "\"\n"
    << "anti_windup_law = \"" << AntiWindupLaw(d) << "\"\n"
    << "Tt = " << Num(d.tracking_time_s) << "  # s, back-calculation (0: unused)\n"
    << "aw_gain = " << Num(d.back_calculation_gain) << "  # 1 - exp(-Ts/Tt) (0: unused)\n"
    << "derivative_on = \"" << DerivativeOnName(d.controller.derivative_on) << "\"\n"
    << "# u_pid = C e" << (on_error ? "" : " - C_d y (derivative on the measurement)")
    << "; coefficients of z, highest power first\n"
    << "C_pid = (" << List(c_num) << ", " << List(c_den) << ")\n"
    << "C_d = (" << List(d_num) << ", " << List(d_den) << ")\n"
    << "# x_k+1 = A x_k + B u_k, y_k = C x_k [" << u << "], x = [x (m), x' (m/s)]\n"
    << "C_plant = ([[" << Num(e(0, 0)) << ", " << Num(e(0, 1)) << "], [" << Num(e(1, 0)) << ", "
    << Num(e(1, 1)) << "]], [[" << Num(e(0, 2)) << "], [" << Num(e(1, 2)) << "]], [["
    << Num(LengthUnitPerMetre(s.unit)) << ", 0.0]], [[0.0]])\n\n"
    << "try:\n"
    << "    from scipy import signal as _signal\n"
    << "    C = _signal.dlti(*C_pid, dt=Ts)\n"
    << "    G = _signal.dlti(*C_plant, dt=Ts)\n"
    << "except ImportError:  # the numbers above still serve\n"
    << "    C = G = None\n";
  return o.str();
}

}  // namespace pzt::render

#include "pipeline_plots.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>

#include "plot.hpp"
#include "pzt/core/signals.hpp"
#include "pzt/io/signal_spec.hpp"
#include "pzt/io/table.hpp"

namespace pzt::cli {

namespace {

using Complex = std::complex<double>;

// log10 w from 1e-1 rad/s to the deployed law's Nyquist frequency.
std::vector<double> Frequencies(const DeployedLoop& loop) {
  const double hi = loop.sampled_branches.front().nyquist_rad_per_s();
  std::vector<double> w;
  for (double e = -1.0; e < std::log10(hi); e += 0.02) w.push_back(std::pow(10.0, e));
  w.push_back(hi);
  return w;
}

double Db(Complex c) { return 20.0 * std::log10(std::abs(c)); }

// A linearisation at a limit (an opened loop) has |L| = 0: points gnuplot cannot draw are left
// out rather than failing the plot.
void Push(Series* s, double x, double y) {
  if (std::isfinite(x) && std::isfinite(y)) s->x.push_back(x), s->y.push_back(y);
}

// The deployed loop's linear response to a step of `step_V` at the plant input: x [m] every
// sample, the law as its impulse response (the rising branch).
std::vector<double> DisturbanceStep(const tune::SampledLoopResponse& r, double step_V,
                                    size_t samples) {
  std::vector<double> x(samples, 0.0);
  Eigen::Vector2d state = Eigen::Vector2d::Zero();
  double running = 0.0;  // sum of x, for the integral
  const size_t n_fir = r.impulse_V_per_m.size();
  for (size_t k = 0; k < samples; ++k) {
    x[k] = state[0];
    running += x[k];
    double u = r.integral_V_per_m * running;
    for (size_t n = 0; n < std::min(k + 1, n_fir); ++n) u += r.impulse_V_per_m[n] * x[k - n];
    state = r.phi * state + r.gamma * (u + step_V);
  }
  return x;
}

// Panels without their empty series (gnuplot refuses to plot nothing).
std::vector<Panel> Drawable(std::vector<Panel> panels) {
  for (Panel& p : panels)
    p.series.erase(std::remove_if(p.series.begin(), p.series.end(),
                                  [](const Series& s) { return s.x.empty(); }),
                   p.series.end());
  panels.erase(
      std::remove_if(panels.begin(), panels.end(), [](const Panel& p) { return p.series.empty(); }),
      panels.end());
  return panels;
}

}  // namespace

double PlotWindow(const DeployedLoop& loop) {
  const double horizon = loop.trace.t_s.empty() ? 1.0 : loop.trace.t_s.back();
  return std::clamp(2.0 * loop.arrival_s, std::min(5e-3, horizon), horizon);
}

void WriteLoopPlots(const std::string& dir, const DeployedLoop& loop, const std::string& scenario,
                    double window_s) {
  // Deployed run over the window, as CSV.
  const Trace& tr = loop.trace;
  std::vector<std::vector<double>> deployed(4);
  for (size_t i = 0; i < tr.t_s.size() && tr.t_s[i] <= window_s; ++i) {
    deployed[0].push_back(tr.t_s[i]);
    deployed[1].push_back(tr.u_ref_V[i]);
    deployed[2].push_back(tr.u_V[i]);
    deployed[3].push_back(tr.x_m[i]);
  }
  WriteCsvAtomically(dir + "/deployed.csv", {"t_s", "u_ref_V", "u_V", "x_m"},
                     {&deployed[0], &deployed[1], &deployed[2], &deployed[3]});

  const Table t = ReadTable(dir + "/step_response.csv");
  const int tc = FindColumn(t, "t_s"), xc = FindColumn(t, "x_m"), uc = FindColumn(t, "u_V");
  Series xc_s{"continuous design", {}, {}}, uc_s{"continuous design", {}, {}};
  for (size_t i = 0; i < t.rows() && t.columns[tc][i] <= window_s; ++i) {
    xc_s.x.push_back(t.columns[tc][i] * 1e3);
    xc_s.y.push_back(t.columns[xc][i] * 1e6);
    uc_s.x.push_back(t.columns[tc][i] * 1e3);
    uc_s.y.push_back(t.columns[uc][i]);
  }
  const SignalPtr reference = ParseSignalSpec(scenario);
  const double d = loop.spec.model.d_m_per_V;
  Series ref{"reference d u_ref", {}, {}}, xd{"deployed law (sensor noise)", {}, {}, "steps"},
      ud{"deployed law (sensor noise)", {}, {}, "steps"};
  for (size_t i = 0; i < deployed[0].size(); ++i) {
    const double t_ms = deployed[0][i] * 1e3;
    ref.x.push_back(t_ms);
    ref.y.push_back(d * reference->Value(deployed[0][i]) * 1e6);
    xd.x.push_back(t_ms);
    xd.y.push_back(deployed[3][i] * 1e6);
    ud.x.push_back(t_ms);
    ud.y.push_back(deployed[2][i]);
  }
  // A disturbance of a tenth of the drive range at the plant input, through the linear loop.
  const tune::SampledLoopResponse& rising = loop.sampled_branches.front();
  const double step_V = 0.1 * loop.drive_range_V;
  const size_t samples = static_cast<size_t>(window_s / rising.sample_time_s) + 1;
  const std::vector<double> dx = DisturbanceStep(rising, step_V, samples);
  Series dist{"x after the step", {}, {}, "steps"};
  for (size_t k = 0; k < dx.size(); ++k) {
    dist.x.push_back(k * rising.sample_time_s * 1e3);
    dist.y.push_back(dx[k] * 1e6);
  }
  std::ostringstream dist_title;
  dist_title << "Input-disturbance step of " << step_V << " V at t = 0 (deployed law, linearised)";
  WritePng(dir + "/step_response.png",
           Drawable({{"Step response: reference, continuous design, deployed law",
                      "t [ms]",
                      "x [um]",
                      {ref, xc_s, xd}},
                     {"Applied voltage", "t [ms]", "u [V]", {uc_s, ud}},
                     {dist_title.str(), "t [ms]", "x [um]", {dist}}}));

  // Bode: L, S, T continuous and discrete (rising branch), noise to command.
  const std::vector<double> w = Frequencies(loop);
  Series lc{"L continuous", {}, {}}, ld{"L deployed", {}, {}}, sc{"S continuous", {}, {}},
      sd{"S deployed", {}, {}}, tc_{"T continuous", {}, {}}, td{"T deployed", {}, {}},
      pc{"L continuous", {}, {}}, pd{"L deployed", {}, {}},
      nu{"noise to command, deployed", {}, {}};
  const tune::LinearLoop& cont = loop.continuous_branches.front();
  double unwrap_c = 0, unwrap_d = 0, prev_c = 0, prev_d = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    const double lw = std::log10(w[i]);
    const Complex l_c = cont.ReturnRatio(w[i]), l_d = rising.ReturnRatio(w[i]);
    const Complex s_c = 1.0 / (1.0 + l_c), s_d = 1.0 / (1.0 + l_d);
    for (auto [series, value] : {std::pair{&lc, Db(l_c)},
                                 {&ld, Db(l_d)},
                                 {&sc, Db(s_c)},
                                 {&sd, Db(s_d)},
                                 {&tc_, Db(l_c * s_c)},
                                 {&td, Db(l_d * s_d)}}) {
      Push(series, lw, value);
    }
    // Phase unwrapped along w, in degrees.
    const double ac = std::arg(l_c) * 180 / M_PI, ad = std::arg(l_d) * 180 / M_PI;
    if (i > 0) {
      unwrap_c += std::remainder(ac - prev_c, 360.0);
      unwrap_d += std::remainder(ad - prev_d, 360.0);
    } else {
      unwrap_c = ac, unwrap_d = ad;
    }
    prev_c = ac, prev_d = ad;
    Push(&pc, lw, unwrap_c);
    Push(&pd, lw, unwrap_d);
    Push(&nu, lw, Db(rising.Controller(w[i]) * s_d * 1e-6));  // V per um of sensor noise
  }
  const char* xl = "log10 w [rad/s]";
  WritePng(
      dir + "/bode.png",
      Drawable({{"Return ratio |L| (loop broken at the plant input)", xl, "|L| [dB]", {lc, ld}},
                {"Phase of L", xl, "arg L [deg]", {pc, pd}},
                {"Sensitivity S and complementary sensitivity T", xl, "[dB]", {sc, sd, tc_, td}},
                {"Sensor noise to command |C S|", xl, "[dB re 1 V/um]", {nu}}}));

  // Nyquist of L (both), clipped to |L| <= 4 where the margins are read, with the unit circle
  // around -1 at the Ms limit.
  Series nc{"L continuous", {}, {}}, nd{"L deployed", {}, {}}, circle{"|1 + L| = 1/1.7", {}, {}},
      minus1{"-1", {-1.0}, {0.0}, "points pt 7"};
  for (double lw = -1.0; lw <= std::log10(w.back()); lw += 0.005) {
    const double f = std::pow(10.0, lw);
    for (auto [series, l] : {std::pair{&nc, cont.ReturnRatio(f)}, {&nd, rising.ReturnRatio(f)}})
      if (std::abs(l) <= 4.0) Push(series, l.real(), l.imag());
  }
  for (int i = 0; i <= 100; ++i) {
    const double phi = 2 * M_PI * i / 100;
    circle.x.push_back(-1.0 + std::cos(phi) / 1.7);
    circle.y.push_back(std::sin(phi) / 1.7);
  }
  WritePng(dir + "/nyquist.png",
           {{"Nyquist of L (|L| <= 4)", "Re L", "Im L", {nc, nd, circle, minus1}}}, 1, 800, 700);
}

}  // namespace pzt::cli

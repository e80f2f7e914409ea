#pragma once
// The Prandtl-Ishlinskii (PI) family as identify models (model.hpp), in series with the stage's
// linear dynamics (docs/model.md, "Prandtl-Ishlinskii"):
//
//   m x'' + b x' + k x = k v,   v = sum_j w_j F_{r_j}[u] + g2 u^2 + sum_c g_c C_c[u]
//
// F_r the classical play (backlash) operator of threshold r, F_r[u](t) = max(u - r, min(u + r,
// F_r(t-))); thresholds r_j = j r_max / 15, j = 0..14 (r_0 = 0 is the linear term), with r_max
// half the training input's range (thresholds beyond the training half-amplitude overfit);
// weights w_j >= 0 (a non-negative PI operator is monotone, and its inverse is again a PI
// operator). g2 u^2 an even term (fixed at 0 unless freed: --free g2). C_c[u] a first-order lag
// of the input with time constant 0.1, 1, 10, 100 s (creep; their gains fixed at 0 unless
// freed: --free creep_0.1s ...). From voltage and displacement only m/k and b/k are identifiable,
// so k is fixed as the stage's. The operators' memory starts as a rise from 0 V to the first sample
// (zero-history and rest alike; rest puts the mechanics at equilibrium), the lags at 0 V
// (zero-history) or at u(t0) (rest).
//
// The weights, g2 and the creep gains enter the output linearly: the default start solves them
// by non-negative least squares for each of a grid of lags (variable projection), and the fit
// refines them with m and b as bounded parameters (w_j >= 0).

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "pzt/identify/model.hpp"
#include "pzt/identify/piezo_stage.hpp"

namespace pzt::identify {

class PrandtlIshlinskiiModel : public Model {
 public:
  static constexpr int kOperators = 15;
  static constexpr int kCreep = 4;
  static constexpr std::array<double, kCreep> kCreepTau_s = {0.1, 1.0, 10.0, 100.0};
  enum Index { kM, kB, kK, kRMax, kWeight0, kG2 = kWeight0 + kOperators, kCreep0 };
  static constexpr int kParameters = kCreep0 + kCreep;  // 24
  static constexpr int kStates = 2;                     // x0, v0

  PrandtlIshlinskiiModel();
  const std::string& Tag() const override { return tag_; }
  const std::string& Summary() const override { return summary_; }
  const std::string& InputUnit() const override;
  const std::vector<ParameterInfo>& Parameters() const override { return params_; }
  const std::vector<ParameterInfo>& InitialStates() const override;
  const std::vector<Combination>& Identifiable() const override;
  std::string CheckFreeSet(const std::vector<bool>& free,
                           const std::vector<double>& values) const override;
  std::vector<double> ValuesFromLogs(const std::vector<StageLog>& logs,
                                     std::vector<double> values) const override;
  std::vector<double> DefaultStart(const std::vector<StageLog>& logs,
                                   const std::vector<bool>& given, std::vector<double> values,
                                   InitialStateKind initial,
                                   const ModelOptions& options) const override;
  double FastestPole_rad_per_s(const std::vector<double>& values) const override {
    return PiezoStage::Pole(values[kM], values[kB], values[kK]);
  }
  ModelExample Example() const override;
  bool StartIsGlobal() const override { return true; }  // the lag searched, the rest projected

  // The linear terms' inputs at every sample (kOperators play outputs, u^2, the creep lags),
  // which do not depend on the fitted parameters: the thresholds are fixed.
  static constexpr int kLinear = kCreep0 - kWeight0 + kCreep;  // 20
  struct Basis {
    std::vector<std::array<double, kLinear>> columns;
  };
  static const Basis& BasisOf(const SampledSignal& input, double r_max_V, InitialStateKind initial,
                              InputHold hold);

  template <typename T, class OnSample>
  static bool Simulate(const T* p, const SimulationInput& in, const T* state0,
                       OnSample&& on_sample) {
    const ModelOptions& options = *in.options;
    const std::vector<double>& t = in.input->times();
    const size_t n = t.size();
    const double m = ScalarValue(p[kM]), b = ScalarValue(p[kB]), k = ScalarValue(p[kK]);
    const double pole = PiezoStage::Pole(m, b, k);
    if (!std::isfinite(pole) || !(pole > 0) || !(k > 0)) return false;
    const Basis& basis = BasisOf(*in.input, ScalarValue(p[kRMax]), in.initial, options.input_hold);
    auto drive = [&](size_t i) {  // v at sample i
      T v(0.0);
      for (int c = 0; c < kLinear; ++c)
        if (basis.columns[i][c] != 0.0) v += p[kWeight0 + c] * basis.columns[i][c];
      return v;
    };
    const T k_over_m = p[kK] / p[kM], b_over_m = p[kB] / p[kM];
    T v_now = drive(0);
    T x = in.initial == InitialStateKind::kEstimate ? state0[0] : v_now, rate(0.0);
    if (in.initial == InitialStateKind::kEstimate) rate = state0[1];
    // Zero-history: at rest at 0 V, the drive jumping to v(t0) at the first sample.
    if (in.initial == InitialStateKind::kZeroHistory) x = T(0.0);
    on_sample(0, x, rate);
    const bool hold = options.input_hold == InputHold::kZeroOrderHold;
    for (size_t i = 0; i + 1 < n; ++i) {
      const double dt = t[i + 1] - t[i];
      const double steps = std::max(1.0, std::ceil(dt * pole / options.stability_fraction));
      if (!(steps <= options.max_substeps)) return false;
      const T v_next = drive(i + 1);
      const T slope = hold ? T(0.0) : (v_next - v_now) / dt;
      const double h = dt / steps;
      // RK4 of x' = rate, rate' = k/m (v - x) - b/m rate, v linear over the interval.
      auto accel = [&](const T& xs, const T& vs, double s) {
        return k_over_m * (v_now + slope * s - xs) - b_over_m * vs;
      };
      for (int step = 0; step < int(steps); ++step) {
        const double s = step * h;
        const T a1 = accel(x, rate, s);
        const T x2 = x + 0.5 * h * rate, r2 = rate + 0.5 * h * a1;
        const T a2 = accel(x2, r2, s + 0.5 * h);
        const T x3 = x + 0.5 * h * r2, r3 = rate + 0.5 * h * a2;
        const T a3 = accel(x3, r3, s + 0.5 * h);
        const T x4 = x + h * r3, r4 = rate + h * a3;
        const T a4 = accel(x4, r4, s + h);
        x += h / 6.0 * (rate + 2.0 * r2 + 2.0 * r3 + r4);
        rate += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
      }
      if (!(std::abs(ScalarValue(x)) <= options.divergence_limit_m)) return false;
      v_now = v_next;
      on_sample(i + 1, x, rate);
    }
    return true;
  }

 private:
  // DefaultStart's search on the first log (DefaultStart keeps its last answer).
  std::vector<double> Search(const StageLog& log, const std::vector<bool>& given,
                             std::vector<double> values, InitialStateKind initial,
                             const ModelOptions& options) const;
  std::string tag_, summary_;
  std::vector<ParameterInfo> params_;
};

ModelPtr MakePrandtlIshlinskiiModel();  // "pi"

}  // namespace pzt::identify

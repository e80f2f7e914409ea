#include "pzt/core/sampled_data.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

#include "pzt/core/errors.hpp"
#include "pzt/core/hysteresis.hpp"
#include "pzt/core/hysteresis_update.hpp"
#include "pzt/core/stage_hysteresis.hpp"

namespace pzt {

namespace {

// Gauss-Legendre nodes and weights on [0, 1], three points: exact for polynomials of degree 5.
constexpr int kNodes = 3;
constexpr double kNode[kNodes] = {0.5 - 0.3872983346207417, 0.5, 0.5 + 0.3872983346207417};
constexpr double kWeight[kNodes] = {5.0 / 18, 8.0 / 18, 5.0 / 18};
// Pieces of a sample are at most this long against the fastest pole (|lambda| tau), so that
// Gauss-Legendre and the Taylor series below are accurate to rounding.
constexpr double kPieceLength = 0.25;

// The plant [x, x'] under a held drive: x'' = a_x x + a_v x' + c, with c the acceleration of
// the held voltage and hysteresis at rest, constant over a sample.
struct HeldPlant {
  Eigen::Matrix2d a;
  double fastest_rad_per_s;

  int PiecesFor(double length_s) const {
    return std::max(1, static_cast<int>(std::ceil(length_s * fastest_rad_per_s / kPieceLength)));
  }
  // [x, x'] after s (|lambda| s <= kPieceLength) by the Taylor series of the solution: the
  // derivatives follow d_{k+2} = a_x d_k + a_v d_{k+1} (+ c for k = 0).
  Eigen::Vector2d Taylor(const Eigen::Vector2d& x0, double c, double s) const {
    double d0 = x0[0], d1 = x0[1], term = 1.0;
    Eigen::Vector2d out(d0, d1);
    for (int k = 0; k < 20; ++k) {
      const double d2 = a(1, 0) * d0 + a(1, 1) * d1 + (k == 0 ? c : 0.0);
      term *= s / (k + 1);
      out[0] += term * d1;
      out[1] += term * d2;
      d0 = d1;
      d1 = d2;
    }
    return out;
  }
};

// Over tau: Phi(tau) [x, x'](0) + Gamma(tau) c, from the exponential of [[A, e2], [0, 0]] tau.
struct Flow {
  Eigen::Matrix2d phi;
  Eigen::Vector2d gamma;
  Flow(const Eigen::Matrix2d& a, double tau_s) {
    Eigen::Matrix3d aug = Eigen::Matrix3d::Zero();
    aug.topLeftCorner<2, 2>() = a * tau_s;
    aug(1, 2) = tau_s;
    const Eigen::Matrix3d e = aug.exp();
    phi = e.topLeftCorner<2, 2>();
    gamma = e.block<2, 1>(0, 2);
  }
  Eigen::Vector2d operator()(const Eigen::Vector2d& x, double c) const {
    return phi * x + gamma * c;
  }
};

bool AllFinite(const Indices& indices) {
  for (double v : indices.integral)
    if (!std::isfinite(v)) return false;
  return true;
}

struct ErrorIntegrand {
  const Signal& reference;
  double inv_d;
  double operator()(double t, double x_m) const { return reference.Value(t) - x_m * inv_d; }
};

void AddNode(double t, double e, double weight, Indices& out) {
  for (int slot = 0; slot < kIntegralIndexCount; ++slot)
    out.integral[slot] += WeightedIntegrand(IntegralSpec(slot), weight, t, e);
}

// The highest time power among the indices: the moments the closed form needs.
constexpr int MaxTimePower() {
  int k = 0;
  for (const IndexSpec& s : kIndexSpecs) k = s.time_power > k ? s.time_power : k;
  return k;
}

// What the closed form needs of the integral index in each slot, known at compile time so that
// its per-sample sums unroll.
struct SlotForm {
  bool square;  // e^2 (else |e|)
  int time_power;
};
constexpr std::array<SlotForm, kIntegralIndexCount> SlotForms() {
  std::array<SlotForm, kIntegralIndexCount> forms{};
  for (int slot = 0; slot < kIntegralIndexCount; ++slot)
    forms[slot] = {IntegralSpec(slot).error_power == 2, IntegralSpec(slot).time_power};
  return forms;
}
constexpr std::array<SlotForm, kIntegralIndexCount> kSlotForms = SlotForms();
constexpr int MomentsUsed(bool square) {
  int n = 1;
  for (const SlotForm& f : kSlotForms) n = f.square == square ? std::max(n, f.time_power + 1) : n;
  return n;
}
// C(k, j), as a double computed from j = k down.
constexpr double Binomial(int k, int j) {
  double binomial = 1.0;
  for (int i = k; i > j; --i) binomial = binomial * i / (k - i + 1);
  return binomial;
}

// int (t0 + tau)^k |e|^p over a sample from the moments int tau^j |e|^p, with
// (t0 + tau)^k = sum_j C(k, j) t0^(k - j) tau^j, from tau^k down (the highest t0 power last).
template <int k>
double TimeWeighted(const double* moment, const double* t0_power) {
  double sum = moment[k];
  for (int j = k - 1; j >= 0; --j) sum = sum + Binomial(k, j) * t0_power[k - j] * moment[j];
  return sum;
}
// Every slot's index, unrolled at compile time.
template <size_t... slot>
void AddSlots(std::index_sequence<slot...>, const double* t0_power, const double* abs_moment,
              const double* square_moment, Indices& out) {
  ((out.integral[slot] += TimeWeighted<kSlotForms[slot].time_power>(
        kSlotForms[slot].square ? square_moment : abs_moment, t0_power)),
   ...);
}

// Any interval [t0, t1] on which the drive is held: pieces of at most kPieceLength, split at
// the reference's breakpoints and at the zero crossings of e (|e| has a kink there, which
// Gauss-Legendre would integrate to first order only). Returns the state at t1.
Eigen::Vector2d AddGeneral(const HeldPlant& plant, const ErrorIntegrand& e, double t0, double t1,
                           Eigen::Vector2d x, double c, Indices& out) {
  auto gauss = [&](double a, double b, const Eigen::Vector2d& xa) {
    for (int j = 0; j < kNodes; ++j) {
      const double t = a + (b - a) * kNode[j];
      AddNode(t, e(t, plant.Taylor(xa, c, t - a)[0]), (b - a) * kWeight[j], out);
    }
  };
  double a = t0;
  while (a < t1) {
    const double segment_end = std::min(t1, e.reference.NextBreakpoint(a));
    const int pieces = plant.PiecesFor(segment_end - a);
    const double length = (segment_end - a) / pieces;
    for (int p = 0; p < pieces; ++p) {
      const double p0 = a + p * length, p1 = p + 1 == pieces ? segment_end : p0 + length;
      // Zero crossings among samples at the piece's ends and nodes, each refined by bisection.
      double start = p0;
      double e_prev = e(p0, x[0]), t_prev = p0;
      for (int j = 0; j <= kNodes; ++j) {
        const double t = j < kNodes ? p0 + (p1 - p0) * kNode[j] : p1;
        const double e_t = e(t, plant.Taylor(x, c, t - p0)[0]);
        if ((e_prev < 0) != (e_t < 0) && e_prev != 0 && e_t != 0) {
          double lo = t_prev, hi = t;
          for (int it = 0; it < 50 && hi - lo > 1e-15 * std::max(1.0, hi); ++it) {
            const double mid = 0.5 * (lo + hi);
            ((e(mid, plant.Taylor(x, c, mid - p0)[0]) < 0) == (e_prev < 0) ? lo : hi) = mid;
          }
          const double root = 0.5 * (lo + hi);
          gauss(start, root, plant.Taylor(x, c, start - p0));
          start = root;
        }
        e_prev = e_t;
        t_prev = t;
      }
      gauss(start, p1, plant.Taylor(x, c, start - p0));
      x = plant.Taylor(x, c, p1 - p0);
    }
    a = segment_end;
  }
  return x;
}

// The checkpoints where a regular sample looks for a sign change of e: the three
// Gauss-Legendre nodes of each piece and the sample's end (its start is checked too).
std::vector<double> Checkpoints(const HeldPlant& plant, double ts) {
  std::vector<double> tau;
  const int pieces = plant.PiecesFor(ts);
  for (int p = 0; p < pieces; ++p)
    for (int j = 0; j < kNodes; ++j) tau.push_back(ts * (p + kNode[j]) / pieces);
  tau.push_back(ts);
  return tau;
}

// The first row of Phi(tau) (x(tau) from [x, x'](0) with no drive), by pieces of the Taylor
// series.
Eigen::RowVector2d FlowRow(const HeldPlant& plant, double tau_s) {
  const int pieces = plant.PiecesFor(tau_s);
  Eigen::Matrix2d phi = Eigen::Matrix2d::Identity(), piece;
  piece.col(0) = plant.Taylor(Eigen::Vector2d(1.0, 0.0), 0.0, tau_s / pieces);
  piece.col(1) = plant.Taylor(Eigen::Vector2d(0.0, 1.0), 0.0, tau_s / pieces);
  for (int p = 0; p < pieces; ++p) phi = piece * phi;
  return phi.row(0);
}

// A regular sample (length Ts, no breakpoint inside) under a reference constant over it, in
// closed form: the path almost every sample of a step response takes.
//
// With the drive held, x(tau) = x_eq + Phi(tau)_0 [x0 - x_eq, v0] (x_eq the equilibrium of the
// held drive), so e(tau) = w(tau) . z with z = [r - x_eq / d, x0 - x_eq, v0] and
// w = [1, -Phi_00 / d, -Phi_01 / d]. Where e keeps its sign, the indices are moments of w
// (M_k = int tau^k w, G_k = int tau^k w w^T), computed once for Ts: with
// (t0 + tau)^k = sum_j C(k, j) t0^(k - j) tau^j,
//   int t^k |e| = sum_j C(k, j) t0^(k - j) sgn(M_0 z) M_j z,
//   int t^k e^2 = sum_j C(k, j) t0^(k - j) z' G_j z
// (IAE = |M_0 z|, ITAE = t0 IAE + sgn(M_0 z) M_1 z, ISE = z' G_0 z, ITSE = t0 ISE + z' G_1 z).
// Measured from the equilibrium, z is small in the steady state, so the quadratic forms do not
// cancel large terms. Returns false, adding nothing, when e changes sign at a checkpoint.
class ClosedFormSample {
 public:
  ClosedFormSample(const HeldPlant& plant, double ts, double inv_d)
      : inv_d_(inv_d), inv_ax_(1.0 / plant.a(1, 0)) {
    end_ = Flow(plant.a, ts).phi;
    for (double tau : Checkpoints(plant, ts)) check_.push_back(-inv_d * FlowRow(plant, tau));
    // Gauss-Legendre on pieces of the sample: w is smooth, so 3 nodes on pieces of a quarter
    // of the fastest time constant are exact to rounding (as in AddGeneral).
    const int pieces = 4 * plant.PiecesFor(ts);
    for (int k = 0; k < kMoments; ++k) m_[k].setZero(), g_[k].setZero();
    for (int p = 0; p < pieces; ++p)
      for (int j = 0; j < kNodes; ++j) {
        const double tau = ts * (p + kNode[j]) / pieces, weight = ts / pieces * kWeight[j];
        Eigen::Vector3d w;
        w << 1.0, (-inv_d * FlowRow(plant, tau)).transpose();
        double factor = weight;  // weight tau^k
        for (int k = 0; k < kMoments; ++k, factor *= tau) {
          m_[k] += factor * w;
          g_[k] += factor * w * w.transpose();
        }
      }
  }

  bool Add(double t0, double r, const Eigen::Vector2d& x0, double c, Eigen::Vector2d* x1,
           Indices& out) const {
    const double x_eq = -c * inv_ax_;
    const double dx = x0[0] - x_eq, v = x0[1], e_eq = r - x_eq * inv_d_;
    const bool negative = e_eq - dx * inv_d_ < 0;
    for (const Eigen::RowVector2d& row : check_)
      if ((e_eq + row[0] * dx + row[1] * v < 0) != negative) return false;
    const Eigen::Vector3d z(e_eq, dx, v);
    const double mean = m_[0].dot(z);
    // The moments int tau^j |e| and int tau^j e^2 (the zeroth clamped at 0 against rounding),
    // as far as the indices use them, and the powers of t0.
    double abs_moment[kMoments], square_moment[kMoments], t0_power[kMoments];
    t0_power[0] = 1.0;
    for (int j = 1; j < kMoments; ++j) t0_power[j] = t0_power[j - 1] * t0;
    abs_moment[0] = std::abs(mean);
    for (int j = 1; j < kAbsMoments; ++j) abs_moment[j] = mean < 0 ? -m_[j].dot(z) : m_[j].dot(z);
    square_moment[0] = std::max(0.0, z.dot(g_[0] * z));
    for (int j = 1; j < kSquareMoments; ++j) square_moment[j] = z.dot(g_[j] * z);
    AddSlots(std::make_index_sequence<kIntegralIndexCount>(), t0_power, abs_moment, square_moment,
             out);
    const double x_end = end_(0, 0) * dx + end_(0, 1) * v + x_eq;
    const double v_end = end_(1, 0) * dx + end_(1, 1) * v;
    *x1 = Eigen::Vector2d(x_end, v_end);
    return true;
  }

 private:
  double inv_d_, inv_ax_;
  Eigen::Matrix2d end_;
  std::vector<Eigen::RowVector2d> check_;  // -Phi(tau)_0 / d at the checkpoints
  static constexpr int kMoments = MaxTimePower() + 1;
  // The moments the indices use, of |e| and of e^2.
  static constexpr int kAbsMoments = MomentsUsed(false), kSquareMoments = MomentsUsed(true);
  Eigen::Vector3d m_[kMoments];
  Eigen::Matrix3d g_[kMoments];
};

// A regular sample under any reference, with the flows to its quadrature nodes precomputed.
// Returns false, adding nothing, when e changes sign at the nodes (AddGeneral then splits at
// the crossing).
class RegularSample {
 public:
  RegularSample(const HeldPlant& plant, double ts) : ts_(ts), pieces_(plant.PiecesFor(ts)) {
    for (int p = 0; p < pieces_; ++p)
      for (int j = 0; j < kNodes; ++j) node_.emplace_back(plant.a, ts * (p + kNode[j]) / pieces_);
    end_.emplace_back(plant.a, ts);
    e_.resize(node_.size());
  }

  bool Add(const ErrorIntegrand& e, double t0, const Eigen::Vector2d& x0, double c,
           Eigen::Vector2d* x1, Indices& out) {
    *x1 = end_[0](x0, c);
    const bool negative = e(t0, x0[0]) < 0;
    bool crossing = (e(t0 + ts_, (*x1)[0]) < 0) != negative;
    for (size_t i = 0; i < node_.size(); ++i) {
      e_[i] = e(Time(t0, i), node_[i].phi.row(0).dot(x0) + node_[i].gamma[0] * c);
      crossing = crossing || (e_[i] < 0) != negative;
    }
    if (crossing) return false;
    const double w = ts_ / pieces_;
    for (size_t i = 0; i < node_.size(); ++i)
      AddNode(Time(t0, i), e_[i], w * kWeight[i % kNodes], out);
    return true;
  }

 private:
  double Time(double t0, size_t i) const {
    return t0 + ts_ * (static_cast<double>(i / kNodes) + kNode[i % kNodes]) / pieces_;
  }
  double ts_;
  int pieces_;
  std::vector<Flow> node_, end_;
  std::vector<double> e_;
};

// h of a PI plant after the held voltage steps from u_held to u (a monotone move).
double PlayStep(StageHysteresisPath<double>& path, const HysteresisCoefficients<double>& c,
                double u_held, double u) {
  const double h = path(u_held, u - u_held);
  path.Reanchor(c, u_held, u - u_held, h);
  return h;
}

}  // namespace

std::string SampledStartName(SampledStart start) { return NameOf(kSampledStartNames, start); }
SampledStart ParseSampledStart(const std::string& name) {
  return ParseName(kSampledStartNames, "initial state", name);
}

SampledDataResult SimulateSampledData(const StageParams& plant, double model_d_m_per_V,
                                      SignalPtr reference, const SampledController& controller,
                                      double ts, const SimulationOptions& options,
                                      SampledStart start, bool with_trace,
                                      SampledMonitor* monitor) {
  Validate(plant);
  options.Validate();
  if (!(ts > 0 && std::isfinite(ts))) ThrowViolation("sample time", ts, "finite and > 0");
  if (!reference) throw InvalidArgument("SimulateSampledData: the reference is not set");
  const StageMotion<double> motion(plant);
  const HysteresisUpdate advance_hysteresis(HysteresisCoefficients<double>::FromStage(plant));
  HeldPlant held;
  held.a << 0.0, 1.0, motion.Acceleration(1.0, 0.0, 0.0, 0.0),
      motion.Acceleration(0.0, 1.0, 0.0, 0.0);
  held.fastest_rad_per_s = held.a.eigenvalues().cwiseAbs().maxCoeff();
  const ErrorIntegrand e{*reference, 1.0 / model_d_m_per_V};
  std::optional<ClosedFormSample> closed_form;
  std::optional<RegularSample> regular;
  if (reference->PiecewiseConstant())
    closed_form.emplace(held, ts, e.inv_d);
  else
    regular.emplace(held, ts);

  SampledDataResult out;
  const long samples = static_cast<long>(std::ceil(options.t_end_s / ts - 1e-9));
  if (with_trace) out.trace.Reserve(static_cast<size_t>(samples));
  Eigen::Vector2d x = Eigen::Vector2d::Zero(), x_next;  // [x, x'] of the plant
  double h = 0.0, u_held = 0.0;
  StageHysteresisPath<double> play;
  double breakpoint = reference->NextBreakpoint(0.0);
  for (long k = 0; k < samples; ++k) {
    const double t0 = k * ts, t1 = std::min(options.t_end_s, (k + 1) * ts);
    const double u_ref = reference->Value(t0, Side::kRight);
    const double u = controller(t0, u_ref, x[0]);
    // The held voltage steps at the sample: the hysteresis takes the step exactly. From rest
    // the first step is the one from 0 V; from the first command the path starts there
    // (h = 0), as the continuous loop's does.
    if (plant.play)  // PI: the plays from rest at 0 V whatever the start, as identify's fit
      h = k == 0 ? (play = StageHysteresisPath<double>(plant, advance_hysteresis.coefficients(), u))
                       .anchor()
                 : PlayStep(play, advance_hysteresis.coefficients(), u_held, u);
    else if (k > 0 || start == SampledStart::kRestAtZero)
      h = advance_hysteresis(h, u - u_held);
    u_held = u;
    if (with_trace || monitor) {
      const LoopSample<double> recorded{t0, u_ref, u, x[0], h, 0.0, u_ref - x[0] * e.inv_d};
      if (with_trace) out.trace.Append(recorded);
      if (monitor) monitor->Sample(recorded);
    }
    const double c = motion.Acceleration(0.0, 0.0, u, h);  // the held drive of x''
    while (breakpoint <= t0) breakpoint = reference->NextBreakpoint(breakpoint);
    const double t_eps = 1e-12 * std::max(1.0, t1);
    Indices sample;
    const bool is_regular = breakpoint >= t1 - t_eps && std::abs((t1 - t0) - ts) <= t_eps;
    const bool added =
        is_regular && (closed_form ? closed_form->Add(t0, u_ref, x, c, &x_next, sample)
                                   : regular->Add(e, t0, x, c, &x_next, sample));
    if (!added) {
      sample = {};
      x_next = AddGeneral(held, e, t0, t1, x, c, sample);
    }
    x = x_next;
    if (!x.allFinite() || std::abs(x[0]) > options.divergence_limit_m || !AllFinite(sample)) {
      out.status = IntegrationStatus::kDiverged;  // the indices up to the last finite sample
      break;
    }
    out.indices += sample;
  }
  return out;
}

}  // namespace pzt

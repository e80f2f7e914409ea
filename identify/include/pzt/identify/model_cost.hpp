#pragma once
// From a model's equations to identify's residuals, for any model: solver coordinates to
// physical values, the per-log nuisance terms (sensor offset and drift, output delay, initial
// state), the cost mask, and the Ceres autodiff cost. ModelFor<Equations> is how a model
// implements the Model interface of model.hpp:
//
//   class MyModel : public Model {           // tag, parameters, start, ... (model.hpp)
//    public:
//     static constexpr int kParameters = 5, kStates = 3;   // kStates = InitialStates().size()
//     // Calls on_sample(i, y, y') at every sample i of in.input, y the modelled output [m].
//     // p: physical values in Parameters() order; state0: InitialStates() values, used as
//     // in.initial says. False when the run diverges or needs more than max_substeps.
//     template <typename T, class OnSample>
//     static bool Simulate(const T* p, const SimulationInput& in, const T* state0,
//                          OnSample&& on_sample);
//   };
//   ModelPtr MakeMyModel() { return std::make_shared<ModelFor<MyModel>>(); }
//
// and its include and entry in model_registry.cpp (docs/architecture.md, "An identification
// model").

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/QR>

#include "pzt/core/scalar.hpp"
#include "pzt/identify/model.hpp"

namespace pzt::identify {

// Residuals are (measured - predicted) in micrometres, so that Ceres' absolute gradient
// tolerance and the cost it prints mean something at stage scale.
constexpr double kResidualPerMetre = 1e6;

// Physical value of a solver coordinate and back.
inline double ToSolver(const ParameterInfo& info, double value) {
  if (!info.positive) return value / info.scale;
  return value > 0 ? std::log(value) : -INFINITY;
}
template <typename T>
T FromSolver(const ParameterInfo& info, const T& internal) {
  using std::exp;
  return info.positive ? T(exp(internal)) : T(internal * info.scale);
}

// Receives a log's per-sample Jacobian rows as a reduced cost evaluates them
// (LogCostSpec::rows), so that a check of the fit can stream them instead of holding them.
class SampleRows {
 public:
  virtual ~SampleRows() = default;
  // Sample i's Jacobian row: `columns` entries, the model's parameters then the nuisance block
  // (the cost's two parameter blocks side by side); the samples come in time order.
  virtual void Add(size_t i, const double* jacobian_row, int columns) = 0;
};

// One log's cost: what ModelFor::MakeCost needs besides the model.
struct LogCostSpec {
  const SampledSignal* input;
  const std::vector<double>* y_m;
  SimulationInput simulation;
  // Interpolate the output even at delay 0, so that a free delay gets its derivative.
  bool with_delay = false;
  // The first skip_samples residuals are zero (simulated, not fitted): a transient the initial
  // state cannot describe.
  size_t skip_samples = 0;
  // Which of the model's parameters, then its initial states, the fit estimates (empty: all).
  // Only those are carried through the simulation as Jet slots; the others get zero columns.
  std::vector<bool> differentiated = {};
  // The log's residuals reduced to a few by an orthogonal transformation (ReducedRows): Ceres
  // then holds a Jacobian of a few rows, not one per sample (memory; docs/identify.md, "Long
  // logs"). The cost, and the Gauss-Newton matrix and gradient, are those of the samples'
  // residuals (exactly, up to rounding). Not with a robust loss, which weighs single samples.
  bool reduced = false;
  // With `reduced`: where each sample's Jacobian row also goes when the Jacobian is evaluated
  // (null: nowhere).
  SampleRows* rows = nullptr;
  // Which of offset, drift and delay the fit estimates (empty: all). With `reduced`, the
  // columns of what is neither estimated nor differentiated are left out of the reduction (zero
  // in R; the solver does not use them), which makes it cheaper.
  std::vector<bool> base_free = {};
};

// The residuals r and Jacobian J of a log's samples, fed row by row, reduced to R = the upper
// triangle of the QR factorisation of [J r]: with R = [R_J q], ||r + J dx||^2 = ||q + R_J dx||^2
// for every step dx, so a least-squares solver sees the same cost, Gauss-Newton matrix
// J'J = R_J'R_J and gradient J'r = R_J'q from kColumns + 1 rows. Rows are taken in blocks
// (a Householder QR of the block stacked under the R so far), so memory does not grow with
// the log.
//
// Only the `active` columns (indices into the kColumns, ascending) are reduced; the others are
// zero in R. The QR costs ~2 (active + 1)^2 flops per row, so a fit of 8 of 14 columns reduces
// ~2.8x faster than one of all.
template <int kColumns>
class ReducedRows {
 public:
  static constexpr int kRows = kColumns + 1;
  explicit ReducedRows(std::vector<int> active)
      : active_(std::move(active)),
        width_(static_cast<int>(active_.size()) + 1),
        stack_(width_ + kBlock, width_) {
    stack_.setZero();
  }
  // Where the next sample's Jacobian row (the active columns' entries) and then its residual go.
  double* NextRow() {
    if (pending_ == kBlock) Reduce();
    return stack_.row(width_ + pending_++).data();
  }
  const std::vector<int>& active() const { return active_; }
  // R: row k holds the reduced problem's Jacobian row k, then its residual.
  const Eigen::Matrix<double, kRows, kRows> Finish() {
    Reduce();
    Eigen::Matrix<double, kRows, kRows> r = Eigen::Matrix<double, kRows, kRows>::Zero();
    for (int row = 0; row < width_; ++row) {
      for (int j = 0; j + 1 < width_; ++j) r(row, active_[static_cast<size_t>(j)]) = stack_(row, j);
      r(row, kColumns) = stack_(row, width_ - 1);
    }
    return r;
  }

 private:
  static constexpr int kBlock = 256;
  void Reduce() {
    if (pending_ == 0) return;
    qr_.compute(stack_.topRows(width_ + pending_));
    stack_.topRows(width_) = qr_.matrixQR().topRows(width_).template triangularView<Eigen::Upper>();
    pending_ = 0;
  }
  std::vector<int> active_;
  int width_;  // active columns and the residual
  // The R so far (width_ rows), then up to kBlock sample rows not yet reduced.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> stack_;
  Eigen::HouseholderQR<Eigen::MatrixXd> qr_;
  int pending_ = 0;
};

// x at `time` from samples and slopes by cubic Hermite interpolation, so that a delay is a
// smooth parameter; held at the first sample before the log.
template <typename T, typename Time>
T InterpolateOutput(const std::vector<double>& t, const std::vector<T>& x, const std::vector<T>& v,
                    const Time& time) {
  const double tv = ScalarValue(time);
  if (tv <= t.front()) return x.front();
  if (tv >= t.back()) return x.back();
  const size_t i = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), tv) - t.begin()) - 1;
  const double h = t[i + 1] - t[i];
  const Time s = (time - t[i]) / h;
  const Time s2 = s * s, s3 = s2 * s;
  return (2.0 * s3 - 3.0 * s2 + 1.0) * x[i] + (s3 - 2.0 * s2 + s) * h * v[i] +
         (-2.0 * s3 + 3.0 * s2) * x[i + 1] + (s3 - s2) * h * v[i + 1];
}

// The weight of a sample whose output the model gives at `time` (its time minus the delay).
// Before the first sample the model holds the first sample's output: right for a log that starts
// at rest (rest, zero-history), unknown for one cut from a longer run (estimate), whose samples
// that early are not fitted. The weight falls linearly to 0 over one sample interval before the
// first sample, so that the cost stays continuous in the delay.
inline double DelayedSampleWeight(const std::vector<double>& t, double time,
                                  InitialStateKind initial) {
  if (initial != InitialStateKind::kEstimate || time >= t.front() || t.size() < 2) return 1.0;
  return std::max(0.0, 1.0 + (time - t.front()) / (t[1] - t[0]));
}

// Derivative slot `slot` of a scalar, and seeding it: nothing for double or a slot outside the
// Jet (-1: not differentiated).
template <typename T>
double Derivative(const T&, int) {
  return 0.0;
}
template <int N>
double Derivative(const ceres::Jet<double, N>& x, int slot) {
  return slot >= 0 && slot < N ? ScalarTraits<ceres::Jet<double, N>>::Derivative(x, slot) : 0.0;
}
template <typename T>
void Seed(T&, int, double) {}
template <int N>
void Seed(ceres::Jet<double, N>& x, int slot, double derivative) {
  if (slot >= 0 && slot < N)
    ScalarTraits<ceres::Jet<double, N>>::SetDerivative(x, slot, derivative);
}

// d/dtime of InterpolateOutput's value (0 where it holds the first or last sample).
template <typename T>
double InterpolatedSlope(const std::vector<double>& t, const std::vector<T>& x,
                         const std::vector<T>& v, double time) {
  if (time <= t.front() || time >= t.back()) return 0.0;
  const size_t i = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), time) - t.begin()) - 1;
  const double h = t[i + 1] - t[i], s = (time - t[i]) / h, s2 = s * s;
  return ((6.0 * s2 - 6.0 * s) * (ScalarValue(x[i]) - ScalarValue(x[i + 1])) / h +
          (3.0 * s2 - 4.0 * s + 1.0) * ScalarValue(v[i]) +
          (3.0 * s2 - 2.0 * s) * ScalarValue(v[i + 1]));
}

// The cost of one log for Ceres, parameter blocks: the model's parameters (solver coordinates)
// and the log's nuisance block (kNuisanceBase, then the initial states in solver coordinates).
// Only what the simulation depends on and the fit estimates is differentiated through it, with
// one Jet slot per free model parameter and per initial state the log's kind estimates (the
// stage's default: 6 free parameters and h0, not all 8 parameters and 3 states); offset, drift
// and delay act on the simulated output and get their derivatives in closed form. The Jet is
// the smallest of a few sizes that holds the slots (each size is one more instantiation of the
// simulation, so there are few). A run
// that diverges returns false, which Ceres treats as an infeasible step, so no NaN reaches the
// solver.
template <class Equations>
class ModelCost final : public ceres::CostFunction {
 public:
  static constexpr int kParameters = Equations::kParameters, kStates = Equations::kStates;
  static constexpr int kNuisance = kNuisanceBase + kStates;
  static constexpr int kSlots = kParameters + kStates;
  static constexpr int kColumns = kParameters + kNuisance;  // of the Jacobian, both blocks
  using Reduced = ReducedRows<kColumns>;

  ModelCost(const Model* model, const LogCostSpec& spec) : model_(model), spec_(spec) {
    set_num_residuals(spec.reduced ? Reduced::kRows : static_cast<int>(spec.y_m->size()));
    mutable_parameter_block_sizes()->push_back(kParameters);
    mutable_parameter_block_sizes()->push_back(kNuisance);
    for (int k = 0; k < kSlots; ++k) {
      const bool state = k >= kParameters;
      const bool used =
          !(state && spec.simulation.initial == InitialStateKind::kZeroHistory) &&
          (spec.differentiated.empty() || spec.differentiated[static_cast<size_t>(k)]);
      slot_[k] = used ? jet_slots_++ : -1;
    }
    // The reduction's columns: the differentiated parameters and states, and the offset, drift
    // and delay the fit estimates.
    for (int c = 0; c < kColumns; ++c) {
      const int nuisance = c - kParameters;
      const bool base = nuisance >= 0 && nuisance < kNuisanceBase;
      const bool used = base ? spec.base_free.empty() || spec.base_free[size_t(nuisance)]
                             : slot_[c < kParameters ? c : c - kNuisanceBase] >= 0;
      if (used) active_.push_back(c);
    }
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (!jacobians) return Residuals<double>(parameters, residuals, nullptr);
    // The covariance asks for the Jacobian at the solution, where the solver's last step
    // evaluated it: a reduced cost keeps its last R (bitwise what it would compute again).
    if (spec_.reduced && !spec_.rows && last_valid_ && SameAsLast(parameters)) {
      CopyReduced(last_r_, residuals, jacobians);
      return true;
    }
    return WithJets<6, 7, 9, 18, kSlots>(parameters, residuals, jacobians);
  }

 private:
  using ReducedMatrix = Eigen::Matrix<double, Reduced::kRows, Reduced::kRows>;

  bool SameAsLast(double const* const* parameters) const {
    return std::equal(parameters[0], parameters[0] + kParameters, last_parameters_.begin()) &&
           std::equal(parameters[1], parameters[1] + kNuisance,
                      last_parameters_.begin() + kParameters);
  }

  // R's rows for Ceres: its residual column and the two blocks' Jacobian columns.
  static void CopyReduced(const ReducedMatrix& r, double* residuals, double** jacobians) {
    for (int row = 0; row < Reduced::kRows; ++row) {
      residuals[row] = r(row, kColumns);
      for (int k = 0; k < kColumns; ++k) {
        const bool physical = k < kParameters;
        double* j = jacobians[physical ? 0 : 1];
        if (j)
          j[row * (physical ? kParameters : kNuisance) + (physical ? k : k - kParameters)] =
              r(row, k);
      }
    }
  }

  // Residuals with the smallest Jet of the sizes listed that holds jet_slots_.
  template <int N, int... Larger>
  bool WithJets(double const* const* parameters, double* residuals, double** jacobians) const {
    if constexpr (N >= kSlots || sizeof...(Larger) == 0) {
      return Residuals<ceres::Jet<double, kSlots>>(parameters, residuals, jacobians);
    } else {
      if (jet_slots_ <= N)
        return Residuals<ceres::Jet<double, N>>(parameters, residuals, jacobians);
      return WithJets<Larger...>(parameters, residuals, jacobians);
    }
  }

  template <typename T>
  bool Residuals(double const* const* parameters, double* residuals, double** jacobians) const {
    const auto& params = model_->Parameters();
    const auto& states = model_->InitialStates();
    T p[kParameters], state0[kStates];
    for (int i = 0; i < kParameters; ++i) {
      T internal(parameters[0][i]);
      Seed(internal, slot_[i], 1.0);
      p[i] = FromSolver(params[i], internal);
    }
    for (int i = 0; i < kStates; ++i) {
      state0[i] = T(parameters[1][kNuisanceBase + i] * states[i].scale);
      Seed(state0[i], slot_[kParameters + i], states[i].scale);
    }
    double base[kNuisanceBase];
    for (int i = 0; i < kNuisanceBase; ++i) base[i] = parameters[1][i] * kNuisanceUnit[i];

    const std::vector<double>& t = spec_.input->times();
    const std::vector<double>& y = *spec_.y_m;
    double* j_params = jacobians ? jacobians[0] : nullptr;
    double* j_nuisance = jacobians ? jacobians[1] : nullptr;
    bool finite = true;
    // Reduced: the samples' rows go to `reduced` (with a Jacobian) or their squares to
    // sum_squares (the cost alone), and Finish writes the few rows Ceres sees.
    std::unique_ptr<Reduced> reduced;
    if (spec_.reduced && jacobians) reduced = std::make_unique<Reduced>(active_);
    double sum_squares = 0.0;
    // Residual i, weighted by `weight`, from the modelled output at t_i - delay and its slope
    // there; weight_rate = d weight / d delay.
    auto emit = [&](size_t i, const T& modelled, double slope, double weight = 1.0,
                    double weight_rate = 0.0) {
      const double drift_time = t[i] - t.front();
      const double prediction = ScalarValue(modelled) + base[kOffset] + base[kDrift] * drift_time;
      finite = finite && std::isfinite(prediction);
      if (i < spec_.skip_samples) weight = weight_rate = 0.0;
      const double error = (y[i] - prediction) * kResidualPerMetre;
      const double d = -weight * kResidualPerMetre;  // d residual / d prediction
      // The sample's Jacobian row: the parameters' entries, then the nuisance block's.
      auto write_row = [&](double* params_row, double* nuisance_row) {
        if (params_row)
          for (int k = 0; k < kParameters; ++k) params_row[k] = d * Derivative(modelled, slot_[k]);
        if (!nuisance_row) return;
        nuisance_row[kOffset] = d * kNuisanceUnit[kOffset];
        nuisance_row[kDrift] = d * kNuisanceUnit[kDrift] * drift_time;
        nuisance_row[kDelay] = kNuisanceUnit[kDelay] * (-d * slope + weight_rate * error);
        for (int k = 0; k < kStates; ++k)
          nuisance_row[kNuisanceBase + k] = d * Derivative(modelled, slot_[kParameters + k]);
      };
      if (spec_.reduced) {
        if (!reduced) {
          sum_squares += weight * error * weight * error;
          return;
        }
        double full[kColumns];
        write_row(full, full + kParameters);
        if (spec_.rows) spec_.rows->Add(i, full, kColumns);
        double* row = reduced->NextRow();
        const std::vector<int>& active = reduced->active();
        for (size_t j = 0; j < active.size(); ++j) row[j] = full[active[j]];
        row[active.size()] = weight * error;
        return;
      }
      residuals[i] = weight * error;
      write_row(j_params ? j_params + i * kParameters : nullptr,
                j_nuisance ? j_nuisance + i * kNuisance : nullptr);
    };
    const SimulationInput& in = spec_.simulation;
    if (!spec_.with_delay && base[kDelay] == 0.0) {
      const bool ok = Equations::Simulate(
          p, in, state0, [&](size_t i, const T& yi, const T& vi) { emit(i, yi, ScalarValue(vi)); });
      return ok && finite &&
             WriteReduced(parameters, reduced.get(), sum_squares, residuals, jacobians);
    }
    // Reused between calls: a fresh 10k-sample Jet buffer per evaluation costs page faults.
    thread_local std::vector<T> x, rate;
    x.resize(t.size());
    rate.resize(t.size());
    const bool ok = Equations::Simulate(p, in, state0, [&](size_t i, const T& yi, const T& vi) {
      x[i] = yi;
      rate[i] = vi;
    });
    if (!ok) return false;
    for (size_t i = 0; i < t.size(); ++i) {
      const double time = t[i] - base[kDelay];
      const double weight = DelayedSampleWeight(t, time, in.initial);
      const double weight_rate = weight > 0 && weight < 1 ? -1.0 / (t[1] - t[0]) : 0.0;
      emit(i, InterpolateOutput(t, x, rate, time), InterpolatedSlope(t, x, rate, time), weight,
           weight_rate);
    }
    return finite && WriteReduced(parameters, reduced.get(), sum_squares, residuals, jacobians);
  }

  // A reduced cost's rows for Ceres: R's (with a Jacobian), else one residual with the cost.
  bool WriteReduced(double const* const* parameters, Reduced* reduced, double sum_squares,
                    double* residuals, double** jacobians) const {
    if (!spec_.reduced) return true;
    if (!reduced) {
      std::fill(residuals, residuals + Reduced::kRows, 0.0);
      residuals[0] = std::sqrt(sum_squares);
      return std::isfinite(residuals[0]);
    }
    const ReducedMatrix r = reduced->Finish();
    CopyReduced(r, residuals, jacobians);
    last_valid_ = r.allFinite() && !spec_.rows;
    if (last_valid_) {
      last_r_ = r;
      std::copy(parameters[0], parameters[0] + kParameters, last_parameters_.begin());
      std::copy(parameters[1], parameters[1] + kNuisance, last_parameters_.begin() + kParameters);
    }
    return r.allFinite();
  }

  const Model* model_;
  LogCostSpec spec_;
  std::array<int, kSlots> slot_{};  // Jet slot of each parameter, then state; -1: none
  int jet_slots_ = 0;
  std::vector<int> active_;  // the reduction's columns (ReducedRows)
  // The last Jacobian evaluation's R and where it was made (Evaluate).
  mutable bool last_valid_ = false;
  mutable ReducedMatrix last_r_;
  mutable std::array<double, kParameters + kNuisance> last_parameters_{};
};

// A Model from equations: the descriptive part is Equations' own (it derives from Model), the
// simulation and the autodiff cost come from Equations::Simulate.
template <class Equations>
class ModelFor final : public Equations {
 public:
  bool Simulate(const std::vector<double>& values, const SimulationInput& in, const double* state0,
                std::vector<double>* output, std::vector<double>* output_rate) const override {
    const size_t n = in.input->times().size();
    output->assign(n, 0.0);
    if (output_rate) output_rate->assign(n, 0.0);
    return Equations::Simulate(values.data(), in, state0, [&](size_t i, double y, double v) {
      (*output)[i] = y;
      if (output_rate) (*output_rate)[i] = v;
    });
  }

  ceres::CostFunction* MakeCost(const LogCostSpec& spec) const override {
    return new ModelCost<Equations>(this, spec);
  }
};

}  // namespace pzt::identify

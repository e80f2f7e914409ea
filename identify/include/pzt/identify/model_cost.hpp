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
// and one line in model_registry.cpp.

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <ceres/ceres.h>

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

// out(i, prediction) at every sample: y(t_i - delay) + offset + drift (t_i - t_0).
// nuisance: the SI values of {offset, drift, delay}.
template <class Equations, typename T, class Out>
bool PredictWithNuisance(const T* p, const SimulationInput& in, const T* state0, const T* nuisance,
                         bool with_delay, Out&& out) {
  const std::vector<double>& t = in.input->times();
  bool finite = true;
  auto emit = [&](size_t i, const T& y) {
    const T prediction = y + nuisance[kOffset] + nuisance[kDrift] * (t[i] - t.front());
    finite = finite && IsFiniteScalar(prediction);
    out(i, prediction);
  };
  if (!with_delay && ScalarValue(nuisance[kDelay]) == 0.0) {
    const bool ok =
        Equations::Simulate(p, in, state0, [&](size_t i, const T& y, const T&) { emit(i, y); });
    return ok && finite;
  }
  // Reused between calls: a fresh 10k-sample Jet buffer per evaluation costs page faults.
  thread_local std::vector<T> y, rate;
  y.resize(t.size());
  rate.resize(t.size());
  const bool ok = Equations::Simulate(p, in, state0, [&](size_t i, const T& yi, const T& vi) {
    y[i] = yi;
    rate[i] = vi;
  });
  if (!ok) return false;
  for (size_t i = 0; i < t.size(); ++i)
    emit(i, InterpolateOutput(t, y, rate, T(t[i] - nuisance[kDelay])));
  return finite;
}

template <class Equations>
class ModelFor;

// Parameter blocks: the model's parameters (solver coordinates) and the log's nuisance block
// (kNuisanceBase, then the initial states in solver coordinates). A run that diverges returns
// false, which Ceres treats as an infeasible step, so no NaN reaches the solver.
template <class Equations>
struct ModelCostFunctor {
  static constexpr int kNuisance = kNuisanceBase + Equations::kStates;
  const Model* model;
  LogCostSpec spec;

  template <typename T>
  void Physical(const T* internal, const T* nuisance, T* p, T* state0, T* base) const {
    const auto& params = model->Parameters();
    const auto& states = model->InitialStates();
    for (int i = 0; i < Equations::kParameters; ++i) p[i] = FromSolver(params[i], internal[i]);
    for (int i = 0; i < Equations::kStates; ++i)
      state0[i] = nuisance[kNuisanceBase + i] * states[i].scale;
    for (int i = 0; i < kNuisanceBase; ++i) base[i] = nuisance[i] * kNuisanceUnit[i];
  }

  template <typename T>
  bool operator()(const T* internal, const T* nuisance, T* residuals) const {
    T p[Equations::kParameters], state0[Equations::kStates], base[kNuisanceBase];
    Physical(internal, nuisance, p, state0, base);
    const std::vector<double>& y = *spec.y_m;
    const size_t skip = spec.skip_samples;
    return PredictWithNuisance<Equations>(
        p, spec.simulation, state0, base, spec.with_delay, [&](size_t i, const T& prediction) {
          residuals[i] = i < skip ? T(0.0) : (y[i] - prediction) * kResidualPerMetre;
        });
  }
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
    using Functor = ModelCostFunctor<Equations>;
    return new ceres::AutoDiffCostFunction<Functor, ceres::DYNAMIC, Equations::kParameters,
                                           Functor::kNuisance>(new Functor{this, spec},
                                                               static_cast<int>(spec.y_m->size()));
  }
};

}  // namespace pzt::identify

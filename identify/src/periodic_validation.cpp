#include "pzt/identify/periodic_validation.hpp"

#include "pzt/core/errors.hpp"

namespace pzt::identify {

PeriodicLogFit EvaluatePeriodicOnLog(const Model& model, const std::vector<double>& values,
                                     const StageLog& log, const ModelOptions& options,
                                     const PeriodicOptions& periodic,
                                     std::vector<double>* prediction_m) {
  const size_t n = log.size();
  const double dt = log.MedianInterval_s();
  const std::vector<double> nuisance(kNuisanceBase + model.InitialStates().size(), 0.0);
  const auto steady =
      PredictPeriodic<double>(n, periodic, [&](size_t samples, std::vector<double>& out) {
        StageLog repeated;
        repeated.file = log.file;
        repeated.t_s.resize(samples);
        repeated.u_V.resize(samples);
        repeated.y_m.assign(samples, 0.0);
        for (size_t i = 0; i < samples; ++i) {
          repeated.t_s[i] = log.t_s.front() + dt * double(i);
          repeated.u_V[i] = log.u_V[i % n];
        }
        out = PredictOutput(model, values, repeated, nuisance, InitialStateKind::kZeroHistory,
                            options);
        return out.size() == samples;
      });
  if (!steady.simulated)
    throw InvalidArgument(log.file + ": the model does not simulate the periodic input");
  std::vector<double> prediction = steady.output;
  double offset = 0;
  for (size_t i = 0; i < n; ++i) offset += log.y_m[i] - prediction[i];
  offset /= double(n);
  for (double& p : prediction) p += offset;
  PeriodicLogFit result;
  result.fit = ScoreFit(log, prediction);
  result.fit.offset_m = offset;
  result.fit.initial_state = InitialStateKind::kZeroHistory;
  result.fit.initial_state_reason = "periodic steady state";
  result.warmup_periods = steady.warmup_periods;
  result.period_change_m = steady.period_change;
  result.converged = steady.converged;
  if (prediction_m) *prediction_m = std::move(prediction);
  return result;
}

}  // namespace pzt::identify

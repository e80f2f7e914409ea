#include "pzt/identify/workflow.hpp"

#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/identify/diagnostics.hpp"
#include "pzt/identify/fit_json.hpp"
#include "pzt/identify/identify.hpp"
#include "pzt/identify/plausibility.hpp"

namespace pzt::identify {

void IdentifyWorkflowOptions::Validate() const {
  fit.Validate();
  gaps.Validate();
}

PreparedIdentifyLogs PrepareIdentifyLogs(IdentifyLogs logs, const Model& model,
                                         const IdentifyWorkflowOptions& options) {
  PreparedIdentifyLogs out;
  // Gaps integrated through are warnings; split ones, notes.
  out.logs.fit = HandleGaps(
      std::move(logs.fit), options.gaps,
      options.gaps.handling == GapHandling::kIgnore ? &out.gap_warnings : &out.gap_notes);
  GapOptions through = options.gaps;
  if (through.handling == GapHandling::kSplit) {
    through.handling = GapHandling::kIgnore;
    through.ignored_because =
        "a validation log is predicted from its input alone, so it is not split; --gaps refuse "
        "refuses it";
  }
  out.logs.validation = HandleGaps(std::move(logs.validation), through, &out.gap_warnings);
  out.logs.periodic = HandleGaps(std::move(logs.periodic), through, &out.gap_warnings);
  for (const auto* set : {&out.logs.fit, &out.logs.validation, &out.logs.periodic})
    CheckInputUnits(model, *set);
  const size_t skip = options.fit.skip_samples;
  for (const StageLog& log : out.logs.fit)
    if (skip >= log.t_s.size())
      throw InvalidArgument("--skip-samples " + std::to_string(skip) +
                            " is at or beyond the length of " + log.file + " (" +
                            std::to_string(log.t_s.size()) + " samples): nothing is left to fit");
  return out;
}

namespace {

// The validation logs from their input alone: the fit's delay, an initial state chosen per log
// (estimate is not possible without the output, so auto decides instead).
void Validate(const IdentifyOptions& options, const std::vector<StageLog>& validation,
              IdentifyWorkflowResult* r) {
  const double delay_s = r->fit.logs.front().delay_s;
  const InitialStateChoice choice = options.initial_state == InitialStateChoice::kEstimate
                                        ? InitialStateChoice::kAuto
                                        : options.initial_state;
  r->validation_predictions_m.resize(validation.size());
  for (size_t v = 0; v < validation.size(); ++v) {
    std::string reason;
    const InitialStateKind kind = ChooseInitialState(validation[v], choice, &reason);
    r->validation.push_back(EvaluateOnLog(*r->fit.model, r->fit.values, validation[v], delay_s,
                                          kind, r->fit.model_options,
                                          &r->validation_predictions_m[v]));
    r->validation.back().initial_state_reason = reason;
  }
}

void Note(IdentifyWorkflowSummary* s, const std::string& text) {
  s->messages.push_back({IdentifyMessage::Kind::kNote, text});
}
void Warn(IdentifyWorkflowSummary* s, const std::string& text) {
  s->messages.push_back({IdentifyMessage::Kind::kWarning, text});
}

// fit.json's "validation_periodic", with a warning for a log that reached no steady state.
nlohmann::json PeriodicJson(const std::vector<StageLog>& periodic, IdentifyWorkflowResult* r) {
  nlohmann::json out = nlohmann::json::array();
  const Model& model = *r->fit.model;
  for (const StageLog& log : periodic) {
    r->periodic.push_back(EvaluatePeriodicOnLog(model, r->fit.values, log, r->fit.model_options));
    const PeriodicLogFit& p = r->periodic.back();
    nlohmann::json entry = LogFitToJson(model, p.fit);
    entry["warmup_periods"] = p.warmup_periods;
    entry["period_change_m"] = p.period_change_m;
    entry["periodic_converged"] = p.converged;
    out.push_back(entry);
    if (!p.converged) {
      std::ostringstream why;
      why << log.file << ": no periodic steady state after " << p.warmup_periods
          << " warm-up periods (the last two differ by " << p.period_change_m
          << " m RMS); its RMSE includes a transient";
      Warn(&r->summary, why.str());
    }
  }
  return out;
}

void Summarise(const PreparedIdentifyLogs& logs, IdentifyWorkflowResult* r) {
  const IdentifyResult& fit = r->fit;
  IdentifyWorkflowSummary& s = r->summary;
  s.model = fit.model->Tag();
  s.fit_logs = logs.logs.fit.size();
  for (const StageLog& log : logs.logs.fit) s.fit_samples += log.size();
  s.validation_logs = logs.logs.validation.size();
  s.periodic_logs = logs.logs.periodic.size();
  s.rmse_m = fit.logs.front().rmse_m;
  s.fit_percent = fit.logs.front().fit_percent;
  s.rmse_over_noise = fit.diagnostics.rmse_over_noise;
  s.converged = fit.converged;
  s.iterations = fit.iterations;
  s.starts = fit.starts;
  s.termination = fit.termination;
  for (const std::string& note : logs.gap_notes) Note(&s, note);
  if (!fit.identifiability_note.empty()) Note(&s, fit.identifiability_note);
  for (const LogFit& f : fit.logs)
    Note(&s, f.file + ": initial state " + InitialStateKindName(f.initial_state) + " (" +
                 f.initial_state_reason + ")");
  std::ostringstream noise;
  noise << "RMSE / noise = " << fit.diagnostics.rmse_over_noise << " (noise "
        << fit.diagnostics.noise_m
        << " m, white-noise level from the residual's third differences: the top of the band)";
  Note(&s, noise.str());
  for (const LogFit& f : fit.logs)
    Note(&s, f.file + ": noise model " + f.noise_model.Describe(1.0));
  for (const LogFit& f : fit.logs)
    if (f.independent_noise.source != "none")
      Note(&s, f.file + ": independent noise level, " + f.independent_noise.Describe());
  for (const LogFit& f : fit.logs)
    if (!f.spectral_lines.empty())
      Note(&s, f.file + ": spectral lines in the residual (whitened by the noise model): " +
                   DescribeLines(f.spectral_lines));
  for (const LogFit& f : fit.logs)
    if (!f.fitted_lines.empty())
      Note(&s, f.file + ": lines fitted as nuisance sinusoids (--fit-lines): " +
                   DescribeFittedLines(f.fitted_lines));
  if (!fit.delay.note.empty()) Note(&s, "delay: " + fit.delay.note);
  for (const std::string& w : fit.diagnostics.warnings) Warn(&s, w);
}

}  // namespace

IdentifyWorkflowResult RunIdentifyWorkflow(const PreparedIdentifyLogs& logs,
                                           const ParameterSpec& spec,
                                           const IdentifyWorkflowOptions& options) {
  const IdentifyLogs& in = logs.logs;
  IdentifyWorkflowResult r;
  r.fit = Identify(in.fit, spec, options.fit);
  r.fit.linear = FitLinearBaseline(in.fit, in.validation);
  Validate(options.fit, in.validation, &r);
  std::vector<std::string>& warnings = r.fit.diagnostics.warnings;
  for (const std::string& w : logs.gap_warnings) warnings.push_back(w);
  for (const std::string& w : ValidationWarnings(r.fit, spec, r.validation)) warnings.push_back(w);
  if (r.fit.logs.front().rmse_m > r.fit.linear.logs.front().rmse_m)
    warnings.push_back(
        "the fit is worse than the static linear model x = g u + offset (a local minimum); try "
        "--multistart 10");
  for (const std::string& w : ImplausibleUnitWarnings(*r.fit.model, r.fit.values, in.fit))
    warnings.push_back(w);
  r.fit_json = FitToJson(r.fit, r.validation, options.fit);
  r.fit_json["validation_periodic"] = PeriodicJson(in.periodic, &r);
  r.fit_json["gaps"] = nlohmann::json::array();
  for (const auto* list : {&logs.gap_notes, &logs.gap_warnings})
    for (const std::string& text : *list) r.fit_json["gaps"].push_back(text);
  Summarise(logs, &r);
  return r;
}

std::vector<double> FitLogPrediction_m(const IdentifyResult& fit, const StageLog& log,
                                       size_t index) {
  const LogFit& f = fit.logs.at(index);
  std::vector<double> nuisance = {f.offset_m, f.drift_m_per_s, f.delay_s};
  nuisance.insert(nuisance.end(), f.state0.begin(), f.state0.end());
  return PredictOutput(*fit.model, fit.values, log, nuisance, f.initial_state, fit.model_options);
}

size_t IdentifyWorkflowSummary::Warnings() const {
  size_t n = 0;
  for (const IdentifyMessage& m : messages) n += m.kind == IdentifyMessage::Kind::kWarning;
  return n;
}

std::string IdentifyWorkflowSummary::BriefReport() const {
  std::ostringstream out;
  out.precision(4);
  out << model << " fitted to " << fit_logs << (fit_logs == 1 ? " log" : " logs") << " ("
      << fit_samples << " samples): RMSE " << rmse_m << " m, fit " << fit_percent
      << " %, RMSE / noise " << rmse_over_noise << ", " << iterations << " iterations of " << starts
      << (starts == 1 ? " start" : " starts") << ", " << (converged ? "converged" : "NOT converged")
      << "; " << Warnings() << (Warnings() == 1 ? " warning" : " warnings");
  return out.str();
}

std::string IdentifyWorkflowSummary::FullReport() const {
  std::string out = BriefReport() + "\ntermination: " + termination + "\n";
  for (const IdentifyMessage& m : messages)
    out += (m.kind == IdentifyMessage::Kind::kNote ? "note: " : "warning: ") + m.text + "\n";
  return out;
}

}  // namespace pzt::identify

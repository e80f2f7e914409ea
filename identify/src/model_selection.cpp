#include "pzt/identify/model_selection.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/identify/identify.hpp"

namespace pzt::identify {

const std::vector<ModelCandidate>& AutoCandidates() {
  // One line per family; the order is the table's. Fewest parameters first breaks ties.
  static const std::vector<ModelCandidate> candidates = {
      {"piezo-stage", "piezo-stage", {}, "the Bouc-Wen stage (n = 1)"},
      {"pi", "pi", {}, "Prandtl-Ishlinskii, 15 play operators"},
      {"pi+g2", "pi", {"g2"}, "Prandtl-Ishlinskii with the even term g2 u^2"},
  };
  return candidates;
}

std::string AutoCandidateNames() {
  std::string names;
  for (const ModelCandidate& c : AutoCandidates()) names += (names.empty() ? "" : ", ") + c.name;
  return names;
}

ModelCandidate FindCandidate(const std::string& name) {
  for (const ModelCandidate& c : AutoCandidates())
    if (c.name == name) return c;
  for (const ModelPtr& m : ModelRegistry())
    if (m->Tag() == name) return {name, name, {}, m->Summary()};
  std::string valid = "auto, " + ModelTags();
  for (const ModelCandidate& c : AutoCandidates())
    if (c.name != c.model) valid += ", " + c.name;
  throw InvalidArgument("unknown model '" + name + "'; valid: " + valid);
}

std::string CandidateListing() {
  std::string text =
      "\nauto (--model auto) compares these families by block cross-validation on the training\n"
      "logs and fits the one it picks (docs/identify.md, \"Choosing the family\"); each name is\n"
      "also a --model:\n";
  for (const ModelCandidate& c : AutoCandidates()) {
    std::string name = c.name;
    name.resize(std::max<size_t>(name.size() + 1, 22), ' ');
    std::string extra;
    for (const std::string& f : c.free) extra += " --free " + f;
    text += name + c.summary + (extra.empty() ? "" : " (--model " + c.model + extra + ")") + "\n";
  }
  return text;
}

void ModelSelectionOptions::Validate() const {
  if (!(tolerance >= 0 && tolerance < 1))
    ThrowViolation("ModelSelectionOptions::tolerance", tolerance, "0 <= tolerance < 1");
}

namespace {

double CpuSeconds() { return double(std::clock()) / CLOCKS_PER_SEC; }

// The squared residual of `prediction` on samples [from, to) of `log`, the offset refitted
// there (its mean removed), and how many.
std::pair<double, size_t> HeldOutSquares(const StageLog& log, const std::vector<double>& prediction,
                                         size_t from, size_t to) {
  double mean = 0.0;
  for (size_t i = from; i < to; ++i) mean += log.y_m[i] - prediction[i];
  mean /= double(std::max<size_t>(to - from, 1));
  double sum = 0.0;
  for (size_t i = from; i < to; ++i) sum += std::pow(log.y_m[i] - prediction[i] - mean, 2);
  return {sum, to - from};
}

// The first `samples` of a log.
StageLog Head(const StageLog& log, size_t samples) {
  StageLog head = log;
  for (auto* v : {&head.t_s, &head.u_V, &head.y_m}) v->resize(samples);
  if (head.line.size() > samples) head.line.resize(samples);
  return head;
}

// The whole log's prediction with a fit's parameters and its first log's nuisance values.
std::vector<double> WholeLog(const IdentifyResult& fit, const StageLog& log) {
  const LogFit& f = fit.logs.front();
  std::vector<double> nuisance = {f.offset_m, f.drift_m_per_s, f.delay_s};
  for (double s : f.state0) nuisance.push_back(std::isfinite(s) ? s : 0.0);
  return PredictOutput(*fit.model, fit.values, log, nuisance, f.initial_state, fit.model_options);
}

// A log predicted from its input alone by a fit of other samples, as --validate predicts.
std::vector<double> FromInput(const IdentifyResult& fit, const StageLog& log,
                              const IdentifyOptions& options) {
  std::string reason;
  const InitialStateChoice choice = options.initial_state == InitialStateChoice::kEstimate
                                        ? InitialStateChoice::kAuto
                                        : options.initial_state;
  std::vector<double> prediction;
  EvaluateOnLog(*fit.model, fit.values, log, fit.logs.front().delay_s,
                ChooseInitialState(log, choice, &reason), fit.model_options, &prediction);
  return prediction;
}

// The CV's sum of squares and samples for one family.
std::pair<double, size_t> CrossValidate(const std::vector<StageLog>& logs,
                                        const ParameterSpec& spec, const IdentifyOptions& options) {
  double sum = 0.0;
  size_t samples = 0;
  auto add = [&](std::pair<double, size_t> part) {
    sum += part.first;
    samples += part.second;
  };
  if (logs.size() == 1) {
    const StageLog& log = logs.front();
    const size_t half = options.skip_samples + (log.size() - options.skip_samples) / 2;
    const IdentifyResult first = Identify({Head(log, half)}, spec, options);
    add(HeldOutSquares(log, WholeLog(first, log), half, log.size()));
    return {sum, samples};
  }
  for (size_t out = 0; out < logs.size(); ++out) {
    std::vector<StageLog> kept;
    for (size_t l = 0; l < logs.size(); ++l)
      if (l != out) kept.push_back(logs[l]);
    const IdentifyResult fit = Identify(kept, spec, options);
    const std::vector<double> prediction = FromInput(fit, logs[out], options);
    add(HeldOutSquares(logs[out], prediction, options.skip_samples, logs[out].size()));
  }
  return {sum, samples};
}

CandidateScore Score(const ModelCandidate& candidate, const std::vector<StageLog>& logs,
                     const std::function<ParameterSpec(const ModelCandidate&)>& spec_of,
                     const IdentifyOptions& options) {
  CandidateScore score;
  score.candidate = candidate;
  const double t0 = CpuSeconds();
  try {
    const ParameterSpec spec = spec_of(candidate);
    auto fit = std::make_shared<IdentifyResult>(Identify(logs, spec, options));
    double sum = 0.0, n = 0.0;
    for (const LogFit& f : fit->logs) {
      sum += f.rmse_m * f.rmse_m * double(f.fitted_samples);
      n += double(f.fitted_samples);
    }
    score.train_rmse_m = std::sqrt(sum / std::max(n, 1.0));
    score.parameters = fit->free.size();
    score.converged = fit->converged;
    score.fit = fit;
    const auto [squares, samples] = CrossValidate(logs, spec, options);
    score.cv_rmse_m = std::sqrt(squares / double(std::max<size_t>(samples, 1)));
    if (!std::isfinite(score.cv_rmse_m)) score.error = "its cross-validation did not simulate";
  } catch (const InvalidArgument& e) {
    score.error = e.what();
  }
  score.cpu_s = CpuSeconds() - t0;
  return score;
}

std::string Micrometres(double m) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(3);
  out << m * 1e6 << " um";
  return out.str();
}

}  // namespace

ModelSelection SelectModel(const std::vector<StageLog>& fit_logs,
                           const std::function<ParameterSpec(const ModelCandidate&)>& spec_of,
                           const IdentifyOptions& options, const ModelSelectionOptions& selection) {
  selection.Validate();
  if (fit_logs.empty()) throw InvalidArgument("--model auto: no training logs");
  IdentifyOptions quiet = options;
  quiet.delay_search_samples = 0;  // the chosen family's refit searches the delay
  quiet.progress_stream = nullptr;
  ModelSelection s;
  s.blocks = fit_logs.size() == 1
                 ? "the training log's first half fitted, its second half predicted"
                 : "each training log left out in turn, predicted from its input alone";
  for (const ModelCandidate& c : AutoCandidates())
    s.table.push_back(Score(c, fit_logs, spec_of, quiet));
  double best = INFINITY;
  for (const CandidateScore& c : s.table)
    if (c.error.empty()) best = std::min(best, c.cv_rmse_m);
  if (!std::isfinite(best)) {
    std::string why;
    for (const CandidateScore& c : s.table) why += "; " + c.candidate.name + ": " + c.error;
    throw InvalidArgument("--model auto: no family could be fitted" + why);
  }
  const double within = best * (1.0 + selection.tolerance);
  bool found = false;
  for (size_t i = 0; i < s.table.size(); ++i) {
    const CandidateScore& c = s.table[i];
    if (!c.error.empty() || c.cv_rmse_m > within) continue;
    const CandidateScore& k = s.table[s.chosen];
    if (!found || c.parameters < k.parameters ||
        (c.parameters == k.parameters && c.cv_rmse_m < k.cv_rmse_m))
      s.chosen = i;
    found = true;
  }
  const CandidateScore& chosen = s.table[s.chosen];
  std::ostringstream why;
  why << chosen.candidate.name << ": cross-validation RMSE " << Micrometres(chosen.cv_rmse_m)
      << " (lowest " << Micrometres(best) << "); the family with fewest estimated parameters ("
      << chosen.parameters << ") among those within " << 100 * selection.tolerance
      << " % of the lowest";
  s.reason = why.str();
  return s;
}

nlohmann::json ModelSelection::ToJson() const {
  nlohmann::json j;
  j["rule"] =
      "block cross-validation on the training logs (" + blocks +
      "; offset refitted on each held-out block); chosen: the fewest estimated parameters among "
      "the families within the tolerance of the lowest CV RMSE";
  j["chosen"] = table[chosen].candidate.name;
  j["reason"] = reason;
  j["candidates"] = nlohmann::json::array();
  for (const CandidateScore& c : table) {
    nlohmann::json row = {{"name", c.candidate.name},
                          {"model", c.candidate.model},
                          {"free_extra", c.candidate.free},
                          {"parameters", c.parameters},
                          {"train_rmse_m", c.train_rmse_m},
                          {"cv_rmse_m", c.cv_rmse_m},
                          {"cpu_s", c.cpu_s},
                          {"converged", c.converged}};
    if (!c.error.empty()) row["error"] = c.error;
    j["candidates"].push_back(row);
  }
  return j;
}

std::string ModelSelection::Table() const {
  std::ostringstream out;
  out << "| family | estimated | train RMSE | CV RMSE | CPU | converged | |\n"
         "|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < table.size(); ++i) {
    const CandidateScore& c = table[i];
    out.precision(2);
    out << "| " << c.candidate.name << " | " << c.parameters << " | "
        << (c.error.empty() ? Micrometres(c.train_rmse_m) : "-") << " | "
        << (c.error.empty() ? Micrometres(c.cv_rmse_m) : "-") << " | " << std::fixed << c.cpu_s
        << " s | " << (c.converged ? "yes" : "no") << " | "
        << (i == chosen       ? "chosen"
            : c.error.empty() ? ""
                              : "excluded: " + c.error)
        << " |\n";
    out.unsetf(std::ios::fixed);
  }
  out << "\nRule: block cross-validation (" << blocks << "). " << reason << ".\n";
  return out.str();
}

}  // namespace pzt::identify

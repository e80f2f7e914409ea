#include "model_selection_report.hpp"

#include <fstream>

#include "plot.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/identify/log_prediction.hpp"

namespace pzt::cli {

namespace {

using namespace pzt::identify;

std::vector<double> Micrometres(const std::vector<double>& m) {
  std::vector<double> um(m.size());
  for (size_t i = 0; i < m.size(); ++i) um[i] = m[i] * 1e6;
  return um;
}

// The measured loop and a family's, of one log.
Panel LoopPanel(const std::string& title, const StageLog& log, const std::vector<double>& model_m,
                const std::string& unit) {
  return {title,
          "u [" + unit + "]",
          "x [um]",
          {{"measured", log.u_V, Micrometres(log.y_m)}, {"model", log.u_V, Micrometres(model_m)}}};
}

}  // namespace

void WriteModelSelectionReport(const std::string& dir, const ModelSelection& selection,
                               const IdentifyLogs& logs) {
  {
    std::ofstream md(dir + "/model_selection.md");
    md << "# Model families compared on the training logs\n\n" << selection.Table();
    if (!md) throw InvalidArgument("--report: cannot write " + dir + "/model_selection.md");
  }
  Series train{"train RMSE", {}, {}, "linespoints"}, cv{"CV RMSE", {}, {}, "linespoints"};
  std::string names;
  for (size_t i = 0; i < selection.table.size(); ++i) {
    const CandidateScore& c = selection.table[i];
    names += (names.empty() ? "" : ", ") + std::to_string(i + 1) + " " + c.candidate.name +
             (i == selection.chosen ? " (chosen)" : "");
    if (!c.error.empty()) continue;
    train.x.push_back(double(i + 1));
    train.y.push_back(c.train_rmse_m * 1e6);
    cv.x.push_back(double(i + 1));
    cv.y.push_back(c.cv_rmse_m * 1e6);
  }
  WritePng(dir + "/model_selection.png",
           {{"model families: " + names, "family", "RMSE [um]", {train, cv}}});
  for (const CandidateScore& c : selection.table) {
    if (!c.fit) continue;
    const IdentifyResult& fit = *c.fit;
    const std::string unit = fit.model->InputUnit();
    std::vector<Panel> panels;
    for (size_t l = 0; l < logs.fit.size() && l < fit.logs.size(); ++l) {
      const LogFit& f = fit.logs[l];
      std::vector<double> nuisance = {f.offset_m, f.drift_m_per_s, f.delay_s};
      for (double s : f.state0) nuisance.push_back(std::isfinite(s) ? s : 0.0);
      panels.push_back(LoopPanel(c.candidate.name + ", training " + logs.fit[l].file, logs.fit[l],
                                 PredictOutput(*fit.model, fit.values, logs.fit[l], nuisance,
                                               f.initial_state, fit.model_options),
                                 unit));
    }
    for (const StageLog& log : logs.validation) {
      std::string reason;
      std::vector<double> prediction;
      EvaluateOnLog(*fit.model, fit.values, log, fit.logs.front().delay_s,
                    ChooseInitialState(log, InitialStateChoice::kAuto, &reason), fit.model_options,
                    &prediction);
      panels.push_back(
          LoopPanel(c.candidate.name + ", validation " + log.file, log, prediction, unit));
    }
    WritePng(dir + "/loops_" + c.candidate.name + ".png", panels, 2);
  }
}

}  // namespace pzt::cli

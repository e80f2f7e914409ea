#pragma once
// `--model auto`: the model families compared on the training logs alone, by block
// cross-validation (docs/identify.md, "Choosing the family"), and one of them picked.
//
//   ModelSelection s = SelectModel(fit_logs, spec_of, options);  // never a validation log
//   const ModelCandidate& chosen = s.table[s.chosen].candidate;
//
// The blocks are contiguous. One log: its first half is fitted (the log cut there) and
// predicts the second, by simulating the whole log with that fit's parameters and initial
// state, the offset refitted on the held-out half as --validate does (a forward split: the
// reverse, the second half fitted as a window cut mid-run, was measured and rejected: with its
// state estimated the stage's fit of the PI log's second half went to m = 879 kg, gamma < 0 and
// predicted the first half at 2.8 um, and it cost 10x the forward fold; docs/identify.md,
// "Choosing the family"). Several logs: each log is a block, left out in turn and predicted from
// its input alone (EvaluateOnLog). The CV score is the RMSE over every held-out sample. The choice:
// among the families whose CV score is within `tolerance` of the lowest, the one with fewest
// estimated parameters (then the lower score): a richer family has to predict held-out data
// clearly better to be chosen.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pzt/identify/fit_types.hpp"

namespace pzt::identify {

// A family `--model auto` compares: a registered model with parameters freed beyond its
// defaults ("pi" with "g2": the Prandtl-Ishlinskii operator with its even term).
struct ModelCandidate {
  std::string name;               // "pi+g2": in the table, fit.json and --model
  std::string model;              // registry tag
  std::vector<std::string> free;  // freed beyond the model's defaults
  std::string summary;            // one line for --list-models
};
const std::vector<ModelCandidate>& AutoCandidates();
std::string AutoCandidateNames();  // "piezo-stage, pi, ..." for help
std::string CandidateListing();    // --list-models' part on auto: one line per family
// The candidate named `name` (a registered tag alone is a candidate with no extra terms);
// throws InvalidArgument listing both.
ModelCandidate FindCandidate(const std::string& name);

struct ModelSelectionOptions {
  double tolerance = 0.05;  // CV scores within 5 % of the lowest count as a tie
  void Validate() const;
};

struct CandidateScore {
  ModelCandidate candidate;
  size_t parameters = 0;  // estimated: free model parameters and the nuisance ones of log 1
  double train_rmse_m = 0.0, cv_rmse_m = 0.0;  // pooled over the logs / the held-out blocks
  double cpu_s = 0.0;                          // the three fits' CPU time
  bool converged = false;
  std::string error;  // non-empty: the family could not be fitted (excluded), why
  std::shared_ptr<const IdentifyResult> fit;  // on all the training logs (for plots)
};

struct ModelSelection {
  std::vector<CandidateScore> table;
  size_t chosen = 0;
  std::string blocks;  // how the blocks were formed
  std::string reason;  // why the chosen one
  nlohmann::json ToJson() const;
  std::string Table() const;  // markdown
};

// spec_of builds a candidate's spec with the user's settings (throws InvalidArgument when the
// user names a parameter the family lacks: the family is then excluded with that message).
// The fits use `options` without the delay search and progress output; the caller refits the
// chosen family with its own options. Throws InvalidArgument when no family can be fitted.
ModelSelection SelectModel(const std::vector<StageLog>& fit_logs,
                           const std::function<ParameterSpec(const ModelCandidate&)>& spec_of,
                           const IdentifyOptions& options,
                           const ModelSelectionOptions& selection = {});

}  // namespace pzt::identify

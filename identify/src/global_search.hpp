#pragma once
// One global search and fit (docs/identify.md, "Global search"): Identify without its second
// search (internal to the library). The stages run in the order of Search's body and share the
// best fit so far: global_search.cpp has the search for it, best_fit.cpp what is done with it.

#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "pzt/identify/log_prediction.hpp"
#include "start_solver.hpp"

namespace pzt::identify::detail {

// Whether Identify runs a second global search after the first one's result.
bool SecondSearchFollows(const IdentifyOptions& options, const IdentifyResult& first);

class GlobalSearch {
 public:
  // second: this is the second search; the first profiles its intervals only when no second
  // search follows. Throws InvalidArgument for invalid arguments and when no start gives a
  // usable fit.
  static IdentifyResult SearchAndFit(const std::vector<StageLog>& logs, const ParameterSpec& spec,
                                     const IdentifyOptions& options, bool second);

 private:
  // A screening fit's cost, and the start it reached.
  struct Screened {
    double cost;
    size_t kind_set, candidate;
    Start start;
  };
  // The starts the screening tries, the default start first.
  struct Candidates {
    std::vector<std::vector<double>> physical;
    size_t window = 0;  // the window's default start among them (0: none)
  };

  GlobalSearch(const std::vector<StageLog>& logs, const ParameterSpec& spec,
               const IdentifyOptions& options, bool second);

  // The search (global_search.cpp).
  IdentifyResult Search();
  double CostToBeat(const std::vector<InitialStateKind>& kind) const;
  void FitStart(const Start& start, int s, const SolveSettings& settings);
  void ProbeDefaultStart();
  void DropProbe();
  void Screen();
  Candidates DrawCandidates(std::mt19937_64& rng, size_t stride);
  size_t ChooseScreenedKind(const std::vector<std::vector<InitialStateKind>>& kind_sets,
                            const std::vector<double>& best_of_set);
  void QueueScreenedStarts(std::vector<Screened> screened, size_t chosen,
                           const Candidates& candidates,
                           const std::vector<std::vector<InitialStateKind>>& kind_sets);
  void FitQueuedStarts();
  int FitUntilExplained(size_t count, const SolveSettings& settings,
                        const std::function<std::optional<Start>(size_t)>& next);
  void Escalate();
  void Regrid();
  void SettleOnBest();

  // The best fit (best_fit.cpp).
  double StepErrorOverAllowance(const std::vector<double>& fitted, const ModelOptions& finer) const;
  void RefineSteps();
  std::vector<FreeCoordinate> Finish();
  double HeldCost(const std::vector<FreeCoordinate>& free, const std::vector<double>& x,
                  size_t held_j, const SolveSettings& settings) const;
  void ProfileIntervalEnds(const std::vector<FreeCoordinate>& free);

  const std::vector<StageLog>& logs_;
  const ParameterSpec& spec_;
  const IdentifyOptions& options_;
  const bool second_;
  const Model& model_;
  const std::vector<ParameterInfo>& params_;
  StartSolver solver_;
  const SolveSettings full_settings_;  // a full fit's, as the options say

  IdentifyResult result_;
  std::vector<InitialStateKind> kinds_;  // per log: the initial-state kind of the fits
  std::vector<std::string> reasons_;     // ... and why (initial_state_reason)
  std::vector<bool> given_;              // per parameter: its value given
  std::vector<double> values_;           // given values, defaults for the others
  std::vector<double> start_values_;     // the default start
  bool any_free_ = false, all_given_ = false;

  // Declared before the runs on them, so that they are destroyed after.
  std::deque<LogSet> refined_sets_;   // the step refinement's
  const LogSet* best_set_ = nullptr;  // the logs the best fit was solved on

  std::unique_ptr<Run> best_;  // the best full fit so far (null: none usable)
  std::vector<InitialStateKind> best_kinds_;
  int starts_ = 0;                      // full fits so far, and queued ones while they run
  std::vector<Start> full_starts_;      // queued for the full fit
  std::vector<Start> reserve_;          // screened starts without a full fit, best first
  bool probe_kept_ = false;             // the default start's converged probe is a full fit
  std::unique_ptr<Run> dropped_probe_;  // the answer still when no start is usable
  std::vector<InitialStateKind> dropped_probe_kinds_;
};

}  // namespace pzt::identify::detail

#pragma once
// Callbacks any tuner accepts (ensmallen-style): progress, early stopping and the like are
// not code inside the tuners. The Objective wrapper calls them after every evaluation, always
// from the tuner's thread and in the deterministic order of the candidates.

#include <chrono>
#include <iosfwd>
#include <string>
#include <vector>

#include "pzt/tune/options.hpp"

namespace pzt::tune {

class Problem;

enum class CallbackAction { kContinue, kStop };

struct EvaluationEvent {
  long evaluations = 0;  // including this one
  long budget = 0;
  double value = 0.0;      // of this evaluation (penalised, finite)
  bool abandoned = false;  // value is a lower bound: the evaluation stopped once past its bound
  double best = 0.0;       // best so far, this one included
  bool improved = false;
  double elapsed_s = 0.0;
  const std::vector<double>* x = nullptr;
};

class Callback {
 public:
  virtual ~Callback() = default;
  virtual void OnBegin(const Problem& problem, const TuneOptions& options) {
    (void)problem;
    (void)options;
  }
  virtual CallbackAction OnEvaluation(const EvaluationEvent& event) {
    (void)event;
    return CallbackAction::kContinue;
  }
  virtual void OnEnd(const TuneResult& result) { (void)result; }
};

// A one-line bar on a stream (stderr in the CLI), shown only once a run has lasted
// show_after_s, so that short runs print nothing; redrawn at most every redraw_s.
class ProgressBar : public Callback {
 public:
  explicit ProgressBar(std::ostream& out, double show_after_s = 1.0, double redraw_s = 0.1);
  void OnBegin(const Problem& problem, const TuneOptions& options) override;
  CallbackAction OnEvaluation(const EvaluationEvent& event) override;
  void OnEnd(const TuneResult& result) override;

 private:
  void Draw(const EvaluationEvent& event);
  std::ostream& out_;
  double show_after_s_, redraw_s_, last_draw_s_ = -1.0;
  bool shown_ = false;
  double time_limit_s_ = 0.0;
};

// Stops once the best value has not improved by more than relative_tolerance |best| within
// patience evaluations.
class PlateauStop : public Callback {
 public:
  PlateauStop(long patience, double relative_tolerance = 1e-6);
  void OnBegin(const Problem& problem, const TuneOptions& options) override;
  CallbackAction OnEvaluation(const EvaluationEvent& event) override;

 private:
  long patience_;
  double relative_tolerance_;
  double reference_best_ = 0.0;
  long reference_evaluations_ = 0;
  bool started_ = false;
};

}  // namespace pzt::tune

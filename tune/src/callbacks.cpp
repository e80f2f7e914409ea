#include "pzt/tune/callbacks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "pzt/core/errors.hpp"

namespace pzt::tune {

ProgressBar::ProgressBar(std::ostream& out, double show_after_s, double redraw_s)
    : out_(out), show_after_s_(show_after_s), redraw_s_(redraw_s) {}

void ProgressBar::OnBegin(const Problem& problem, const TuneOptions& options) {
  (void)problem;
  shown_ = false;
  last_draw_s_ = -1.0;
  time_limit_s_ = options.time_limit_s;
}

void ProgressBar::Draw(const EvaluationEvent& e) {
  // Whichever limit is nearer decides how full the bar is.
  double fraction = static_cast<double>(e.evaluations) / static_cast<double>(e.budget);
  if (std::isfinite(time_limit_s_)) fraction = std::max(fraction, e.elapsed_s / time_limit_s_);
  fraction = std::min(fraction, 1.0);
  const int width = 30;
  const int filled = static_cast<int>(fraction * width);
  char line[160];
  std::snprintf(line, sizeof line, "\r[%s%s] %3d%% %ld/%ld evaluations, best %.6g, %.1f s",
                std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(),
                static_cast<int>(100 * fraction), e.evaluations, e.budget, e.best, e.elapsed_s);
  out_ << line << std::flush;
  shown_ = true;
  last_draw_s_ = e.elapsed_s;
}

CallbackAction ProgressBar::OnEvaluation(const EvaluationEvent& e) {
  if (e.elapsed_s >= show_after_s_ && e.elapsed_s - last_draw_s_ >= redraw_s_) Draw(e);
  return CallbackAction::kContinue;
}

void ProgressBar::OnEnd(const TuneResult& result) {
  if (!shown_) return;
  EvaluationEvent e;
  e.evaluations = result.evaluations;
  e.budget = std::max(result.evaluations, 1L);
  e.best = result.value;
  e.elapsed_s = result.wall_time_s;
  Draw(e);
  out_ << "\n" << std::flush;
}

PlateauStop::PlateauStop(long patience, double relative_tolerance)
    : patience_(patience), relative_tolerance_(relative_tolerance) {
  if (patience < 1) ThrowViolation("PlateauStop::patience", patience, ">= 1");
  if (!(relative_tolerance >= 0))
    ThrowViolation("PlateauStop::relative_tolerance", relative_tolerance, ">= 0");
}

void PlateauStop::OnBegin(const Problem& problem, const TuneOptions& options) {
  (void)problem;
  (void)options;
  started_ = false;
}

CallbackAction PlateauStop::OnEvaluation(const EvaluationEvent& e) {
  if (!started_ || e.best < reference_best_ - relative_tolerance_ * std::abs(reference_best_)) {
    started_ = true;
    reference_best_ = e.best;
    reference_evaluations_ = e.evaluations;
    return CallbackAction::kContinue;
  }
  return e.evaluations - reference_evaluations_ >= patience_ ? CallbackAction::kStop
                                                             : CallbackAction::kContinue;
}

}  // namespace pzt::tune

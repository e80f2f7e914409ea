#pragma once
// Statistics of tuner runs the way COCO / IOHprofiler compute them, on the best-so-far step
// function that a run's history (one point per improvement) defines.

#include <vector>

#include "pzt/tune/options.hpp"

namespace pzt::sweep {

// Sample quantile with linear interpolation between order statistics (R type 7, numpy's
// default): q = 0.5 is the median. values need not be sorted; throws InvalidArgument when empty
// or q is outside [0, 1].
double Quantile(std::vector<double> values, double q);

// Best value after `evaluations` evaluations: +infinity before the first point.
double BestSoFar(const std::vector<tune::HistoryPoint>& history, long evaluations);

// Evaluations the run needed until its best value was <= target; -1 when it never got there.
long EvaluationsToReach(const std::vector<tune::HistoryPoint>& history, double target);

// What one run contributes to the ERT of one target.
struct Attempt {
  long evaluations_to_reach = -1;  // -1: not reached
  long evaluations_used = 0;       // the run's whole length
};

// Expected running time (COCO): the evaluations of all runs, each counted until it reached
// the target or, if it never did, in full, divided by the number of runs that reached it.
// +infinity without a success.
double ExpectedRunningTime(const std::vector<Attempt>& attempts);
double SuccessRate(const std::vector<Attempt>& attempts);  // in [0, 1]; 0 when empty

// Target of precision eps on a problem whose best value over all runs is best:
// best (1 + eps), written best + eps |best| so that it stays above best for any sign.
double TargetValue(double best, double eps);

}  // namespace pzt::sweep

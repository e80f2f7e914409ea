#pragma once
// The experiments of the seed thesis (Minjal 2013, chapters 4-5) and its published numbers,
// rerun on the kernel. Used by `pzt reproduce` and by the tests.

#include <vector>

#include "pzt/core/controller.hpp"
#include "pzt/core/indices.hpp"
#include "pzt/core/integrator.hpp"
#include "pzt/core/observer.hpp"
#include "pzt/core/simulation.hpp"
#include "pzt/core/step_metrics.hpp"

namespace pzt {

// Thesis table 5.3 (PSO gains) and 5.4 (step characteristics of the hybrid 80 V step).
struct PublishedStepRow {
  IndexKind index;
  PidGains gains;
  double rise_time_ms, overshoot_pct, settling_time_ms, steady_state_error_nm;
};
const std::vector<PublishedStepRow>& ThesisStepTable();

// The gains of the thesis' hybrid triangle experiment (section 5.4).
PidGains ThesisTriangleGains();

struct PublishedTriangle {
  double error_min_um, error_max_um, max_error_pct;
};
PublishedTriangle ThesisOpenLoopTriangle();     // -7.43 .. 7.5 um, 10.402 %
PublishedTriangle ThesisFeedforwardTriangle();  // -3.25 .. 3.25 um, 4.507 %
PublishedTriangle ThesisHybridTriangle();       // -0.079 .. 0.071 um, 0.109 %
constexpr double kThesisOpenLoopStepInitialError_um = 72.1;

// Errors r - x with r = d u_ref over the first period of the 0 -> 80 -> 0 V, 1 Hz triangle;
// max_error_pct = 100 max |r - x| / (d 80 V).
struct TriangleResult {
  PublishedTriangle errors;
  Trace trace;
};

struct StepRowResult {
  IndexKind index;
  PidGains gains;
  StepInfo info;    // of x [m], reference d 80 V
  Indices indices;  // of e in volts over [0, 1] s
  double steady_state_error_nm;
  Trace trace;
};

struct ThesisReproduction {
  double open_loop_step_initial_error_um = 0.0;
  TriangleResult open_loop, feedforward, hybrid;
  ObserverDesign observer;
  std::vector<StepRowResult> steps;
};

struct ReproduceOptions {
  IntegratorOptions integrator;
  double sample_interval_s = 1e-5;  // trace resolution for errors and step metrics
  StepInfoOptions step_info;
};

// Runs the triangle in a given mode with the thesis plant and observer.
TriangleResult RunThesisTriangle(LoopMode mode, const PidGains& gains,
                                 const ReproduceOptions& options = {});
StepRowResult RunThesisStep(IndexKind index, const PidGains& gains,
                            const ReproduceOptions& options = {});
ThesisReproduction ReproduceThesis(const ReproduceOptions& options = {});

}  // namespace pzt

#pragma once
// The pipeline, pzt's whole job on one stage log, as a library function: identify the stage,
// tune its hybrid controller for the law it will run (the target's discrete law at Ts, under
// the fit's sensor noise), check the deployed loop (gates, pipeline_gates.hpp), export and
// verify the controller, and write DIR/report.md with plots and DIR/recipe.yaml.
//
// Each step is the pzt command a user would run, run in this process by that command's own
// parser and code (RunCommandLine): the report lists the command lines, and they are exactly
// what ran, so the pipeline is a worked example of using pzt on one's own stage, not a second
// implementation of it.

#include <string>
#include <utility>
#include <vector>

#include "pipeline_options.hpp"

namespace pzt::cli {

// Writes fit.json, identify/, gains.json, step_response.{csv,png}, simulate.json,
// deployed.csv, bode.png, nyquist.png, controller.*, verification.json, recipe.yaml and
// report.md into options.out_dir (created; an existing file in the way is a user error). A
// step's user error throws InvalidArgument naming the step (exit 2); a step whose result is
// unusable, or a refusing gate, throws UnusableResult (exit 3) after writing report.md, which
// says why, and no controller file.
PipelineResult RunPipeline(const PipelineOptions& options,
                           const std::vector<std::pair<std::string, std::string>>& recipe = {});

// The report of a run (pipeline_report.cpp), from the files the steps wrote.
std::string PipelineReport(const PipelineOptions& options, const PipelineResult& result);

}  // namespace pzt::cli

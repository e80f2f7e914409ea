#pragma once
// gains.json: what `pzt tune` hands to `pzt export`, `pzt simulate --gains` and the pipeline.
// This library alone writes and reads it, so that nothing tuned is lost on the way.
//
// Schema (version 2):
//   "format": "pzt-gains", "version": 2, "model": "piezo-stage" (a tag, as in fit.json)
//   "Kp", "Ki", "Kd"    gains on the error in volts [V/V, V/(V s), V s/V]
//   "controller"        every ControllerOptions field (ControllerToJson): mode, limits with
//                       null for none, anti-windup, derivative, observer drive and poles
//   "plant"             stage parameters the gains were tuned on (StageToJson)
//   "observer_model"    what the observer and feedforward assume (StageToJson)
//   "target"            null, or the deployed law the gains were tuned for (TargetToJson)
//   "initial_state"     the stage's state at the first command the tuned loop assumed ("rest"
//                       or "first-command", SampledStart in core/sampled_data.hpp; the
//                       continuous loop always starts at its first command)
//   anything else       the tuning run's record (index, cost, tuner, seed, constraints, ...),
//                       kept as given in `tuning`
// Version 1 files (no "format" key; "model" an object of parameters, or a tag) still read;
// their missing controller options are reported in `missing`.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pzt/core/controller.hpp"
#include "pzt/core/stage.hpp"

namespace pzt {

constexpr int kGainsFileVersion = 2;

struct GainsFile {
  PidGains gains;
  ControllerOptions controller;
  bool has_plant = false, has_observer_model = false;
  StageParams plant, observer_model;
  nlohmann::json target;                             // null: tuned on the continuous loop
  std::string initial_state = "rest";                // SampledStartName()
  nlohmann::json tuning = nlohmann::json::object();  // the run's record, as given
  int version = kGainsFileVersion;
  std::vector<std::string> missing;  // fields a version 1 file did not carry
};

nlohmann::json GainsFileToJson(const GainsFile& file);
// Errors name the file and field (InputError).
GainsFile GainsFileFromJson(const nlohmann::json& j, const std::string& path);
GainsFile ReadGainsFile(const std::string& path);
// Atomic (temporary file renamed into place).
void WriteGainsFile(const std::string& path, const GainsFile& file);

}  // namespace pzt

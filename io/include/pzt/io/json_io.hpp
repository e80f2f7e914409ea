#pragma once
// JSON forms of the kernel's parameters and results, and strict readers for user files.

#include <string>

#include <nlohmann/json.hpp>

#include "pzt/core/controller.hpp"
#include "pzt/core/indices.hpp"
#include "pzt/core/integrator.hpp"
#include "pzt/core/ringing.hpp"
#include "pzt/core/stage.hpp"
#include "pzt/core/step_metrics.hpp"

namespace pzt {

// {"m": .., "b": .., "k": .., "d": .., "alpha": .., "beta": .., "gamma": .., "n": ..} in SI
// units (kg, N s/m, N/m, m/V, -, 1/V, 1/V, -).
// A value as a message shows it: its JSON text, invalid UTF-8 (a string read from a damaged
// YAML or CSV file) replaced rather than thrown, cut to a readable length.
std::string JsonForMessage(const nlohmann::json& value);

nlohmann::json StageToJson(const StageParams& params);
// Reads either such an object or a fit file ({"parameters": {...}}). Missing parameters keep
// the thesis defaults; unknown keys and non-numbers are errors naming the file and field.
StageParams StageFromJson(const nlohmann::json& j, const std::string& file);

// The Prandtl-Ishlinskii stage (StageParams::play): from a fit.json of `pzt identify --model
// pi` (thresholds r_j = j r_max / count, d the major loop's mean slope PlayNominalGain; a
// non-zero g2 or creep gain is refused: the loops do not take them) or from PlayStageToJson's
// {"model": "pi", "m", "b", "k", "d", "thresholds_V": [..], "weights_m_per_V": [..]}.
StageParams PlayStageFromJson(const nlohmann::json& j, const std::string& file);
nlohmann::json PlayStageToJson(const StageParams& params);
// sum_j w_j max(0, 1 - r_j / r_max): the slope of the major loop's chord between -r_max and
// r_max about its centre, the displacement per volt a reference in volts stands for.
double PlayNominalGain(const PlayOperator& op, double r_max_V);
// The first fitted term of a pi fit.json's "parameters" the loops do not take (a non-zero g2
// or creep gain), or "" when there is none.
std::string PlayTermTheLoopsDoNotCarry(const nlohmann::json& parameters);

nlohmann::json GainsToJson(const PidGains& gains);  // {"Kp", "Ki", "Kd"}
// Reads {"Kp", "Ki", "Kd"} (a tune result has more keys, which are ignored).
PidGains GainsFromJson(const nlohmann::json& j, const std::string& file);

nlohmann::json IndicesToJson(const Indices& indices, const CompositeWeights& weights = {});
// Step metrics with times in ms; steady-state error given separately in nm by the caller.
nlohmann::json StepInfoToJson(const StepInfo& info);
// Infinite limits and rates are written as null.
nlohmann::json ControllerToJson(const ControllerOptions& options);
// Reads ControllerToJson's form; absent keys keep the defaults, null limits mean none, unknown
// keys and wrong types are errors naming the file and field (prefixed by `where`).
ControllerOptions ControllerFromJson(const nlohmann::json& j, const std::string& file,
                                     const std::string& where = "controller");
nlohmann::json RingingToJson(const Ringing& ringing);
nlohmann::json IntegrationToJson(const IntegrationStats& stats);

// Parses a JSON file; syntax errors name the file, line and column.
nlohmann::json ReadJsonFile(const std::string& path);
// Writes pretty JSON atomically (temporary file renamed into place).
void WriteJsonFile(const std::string& path, const nlohmann::json& j);

// A finite number at j[key]; errors name the file and field.
double RequireNumber(const nlohmann::json& j, const std::string& key, const std::string& file);

}  // namespace pzt

#include "pzt/tune/gains_file.hpp"

#include "pzt/core/errors.hpp"
#include "pzt/core/sampled_data.hpp"
#include "pzt/io/json_io.hpp"

namespace pzt {

using nlohmann::json;

namespace {
// Keys of the schema itself; every other key is the tuning run's record.
const char* const kSchemaKeys[] = {
    "format",         "version", "model",         "Kp",        "Ki", "Kd", "plant",
    "observer_model", "target",  "initial_state", "controller"};
bool IsSchemaKey(const std::string& key) {
  for (const char* k : kSchemaKeys)
    if (key == k) return true;
  return false;
}
}  // namespace

json GainsFileToJson(const GainsFile& g) {
  json j = g.tuning.is_object() ? g.tuning : json::object();
  for (const char* k : kSchemaKeys) j.erase(k);
  j["format"] = "pzt-gains";
  j["version"] = kGainsFileVersion;
  j["model"] = "piezo-stage";
  j["Kp"] = g.gains.kp;
  j["Ki"] = g.gains.ki;
  j["Kd"] = g.gains.kd;
  j["controller"] = ControllerToJson(g.controller);
  if (g.has_plant) j["plant"] = StageToJson(g.plant);
  if (g.has_observer_model) j["observer_model"] = StageToJson(g.observer_model);
  j["target"] = g.target;
  j["initial_state"] = g.initial_state;
  return j;
}

GainsFile GainsFileFromJson(const json& j, const std::string& path) {
  if (!j.is_object()) throw InputError(path, 0, "", "expected a JSON object with Kp, Ki, Kd");
  if (j.contains("format") && j["format"] == "pzt-controller")
    throw InputError(path, 0, "format",
                     "this is an exported controller, not a gains file; pass the gains.json of "
                     "'pzt tune' (or check it with 'pzt export --check')");
  if (j.contains("format") && j["format"] != "pzt-gains")
    throw InputError(path, 0, "format",
                     "is " + JsonForMessage(j["format"]) + ", expected \"pzt-gains\"");
  GainsFile g;
  g.version = j.contains("format") ? static_cast<int>(RequireNumber(j, "version", path)) : 1;
  if (g.version < 1 || g.version > kGainsFileVersion)
    throw InputError(path, 0, "version",
                     "is " + std::to_string(g.version) + "; this pzt reads versions 1 to " +
                         std::to_string(kGainsFileVersion) + " (a newer pzt wrote it?)");
  // Version 1 wrote the observer's parameters under "model"; version 2 keeps "model" a tag.
  const bool model_is_params = g.version == 1 && j.contains("model") && j["model"].is_object();
  if (j.contains("model") && !model_is_params && j["model"] != "piezo-stage")
    throw InputError(
        path, 0, "model",
        "is " + JsonForMessage(j["model"]) + ": these gains are not for the piezo-stage model");
  g.gains = GainsFromJson(j, path);
  try {
    Validate(g.gains);
  } catch (const InvalidArgument& e) {
    throw InputError(path, 0, "Kp/Ki/Kd", e.what());
  }
  if (j.contains("plant")) {
    g.has_plant = true;
    g.plant = StageFromJson(j["plant"], path);
  }
  const char* observer_key = model_is_params ? "model" : "observer_model";
  if (j.contains(observer_key)) {
    g.has_observer_model = true;
    g.observer_model = StageFromJson(j[observer_key], path);
  }
  if (j.contains("controller")) {
    g.controller = ControllerFromJson(j["controller"], path);
  } else {
    g.missing.push_back("controller");
  }
  if (j.contains("target")) g.target = j["target"];
  if (j.contains("initial_state")) {
    if (!j["initial_state"].is_string())
      throw InputError(path, 0, "initial_state",
                       "expected \"" + JoinNames(kSampledStartNames, "\", \"", "\" or \"") + "\"");
    g.initial_state = j["initial_state"].get<std::string>();
    if (!FindName(kSampledStartNames, g.initial_state))
      throw InputError(path, 0, "initial_state",
                       "is \"" + g.initial_state + "\"; valid: " + JoinNames(kSampledStartNames));
  } else if (g.version == 1) {
    g.initial_state = "first-command";  // what version 1 simulated
  }
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!IsSchemaKey(it.key())) g.tuning[it.key()] = it.value();
  return g;
}

GainsFile ReadGainsFile(const std::string& path) {
  return GainsFileFromJson(ReadJsonFile(path), path);
}

void WriteGainsFile(const std::string& path, const GainsFile& g) {
  WriteJsonFile(path, GainsFileToJson(g));
}

}  // namespace pzt

#include <algorithm>

#include "pzt/core/errors.hpp"
#include "pzt/identify/bouc_wen_oscillator_model.hpp"
#include "pzt/identify/model_cost.hpp"
#include "pzt/identify/piezo_stage.hpp"

namespace pzt::identify {

const std::vector<ModelPtr>& ModelRegistry() {
  // One line per model; the first is the default.
  static const std::vector<ModelPtr> registry = {
      MakePiezoStageModel(),
      MakeBoucWenOscillatorModel(),
  };
  return registry;
}

std::string ModelTags() {
  std::string tags;
  for (const ModelPtr& m : ModelRegistry()) tags += (tags.empty() ? "" : ", ") + m->Tag();
  return tags;
}

ModelPtr FindModel(const std::string& tag) {
  for (const ModelPtr& m : ModelRegistry())
    if (m->Tag() == tag) return m;
  throw InvalidArgument("unknown model '" + tag + "'; valid: " + ModelTags());
}

nlohmann::json Model::ParametersJson(const std::vector<double>& values) const {
  nlohmann::json j = nlohmann::json::object();
  for (size_t i = 0; i < values.size(); ++i) j[Parameters()[i].name] = values[i];
  return j;
}

const std::array<std::string, kNuisanceBase>& BaseNuisanceNames() {
  static const std::array<std::string, kNuisanceBase> names = {"offset", "drift", "delay"};
  return names;
}

std::string InitialStateKindName(InitialStateKind kind) {
  return NameOf(kInitialStateKindNames, kind);
}
InputHold ParseInputHold(const std::string& name) {
  return ParseName(kInputHoldNames, "--input-hold", name);
}
std::string InputHoldName(InputHold hold) { return NameOf(kInputHoldNames, hold); }

void ModelOptions::Validate() const {
  if (!(stability_fraction > 0 && stability_fraction <= 2.5))
    ThrowViolation("ModelOptions::stability_fraction", stability_fraction,
                   "0 < stability_fraction <= 2.5 (RK4 is unstable beyond |h lambda| = 2.78)");
  if (max_substeps < 1) ThrowViolation("ModelOptions::max_substeps", max_substeps, ">= 1");
  if (!(divergence_limit_m > 0))
    ThrowViolation("ModelOptions::divergence_limit_m", divergence_limit_m, "> 0");
}

}  // namespace pzt::identify

#include <algorithm>
#include <cmath>

#include "pzt/core/errors.hpp"
#include "pzt/identify/bouc_wen_oscillator_model.hpp"
#include "pzt/identify/model_cost.hpp"
#include "pzt/identify/piezo_stage.hpp"
#include "pzt/identify/prandtl_ishlinskii_model.hpp"

namespace pzt::identify {

const std::vector<ModelPtr>& ModelRegistry() {
  // One line per model; the first is the default.
  static const std::vector<ModelPtr> registry = {
      MakePiezoStageModel(),
      MakeBoucWenOscillatorModel(),
      MakePrandtlIshlinskiiModel(),
  };
  return registry;
}

std::string ModelTags() {
  std::string tags;
  for (const ModelPtr& m : ModelRegistry()) tags += (tags.empty() ? "" : ", ") + m->Tag();
  return tags;
}

std::string ModelListing() {
  std::string text =
      "model                 free/all  description (parameters free by default / all)\n";
  for (const ModelPtr& m : ModelRegistry()) {
    const auto& params = m->Parameters();
    const auto free = std::count_if(params.begin(), params.end(),
                                    [](const ParameterInfo& p) { return p.free_by_default; });
    std::string count = std::to_string(free) + "/" + std::to_string(params.size());
    std::string tag = m->Tag() + (m->Tag() == kDefaultModel ? " (default)" : "");
    tag.resize(std::max<size_t>(tag.size() + 1, 22), ' ');
    count.resize(std::max<size_t>(count.size() + 1, 10), ' ');
    text += tag + count + m->Summary() + "\n";
  }
  return text;
}

std::string ParameterNamesHelp() {
  std::string text;
  for (const ModelPtr& m : ModelRegistry()) {
    std::string line = "  " + m->Tag() + ":";
    auto add =
        [&](const std::string& word) {  // lines of at most 72 characters (the help indents them)
          if (line.size() + 1 + word.size() > 72) {
            text += line + "\n";
            line = "   ";
          }
          line += " " + word;
        };
    for (const ParameterInfo& p : m->Parameters())
      if (p.free_by_default) add(p.name);
    for (const ParameterInfo& s : m->InitialStates()) add(s.name);
    bool first = true;
    for (const ParameterInfo& p : m->Parameters())
      if (!p.free_by_default) {
        add(first ? "(fixed by default: " + p.name : p.name);
        first = false;
      }
    text += line + (first ? "" : ")") + "\n";
  }
  return text;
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

void SetExampleMultisine(double rate_Hz, size_t samples, double mean, double rms, double f_lo_Hz,
                         double f_hi_Hz, ModelExample* example) {
  const double period_s = double(samples) / rate_Hz, kPi = 3.14159265358979323846;
  const int first = std::max(1, int(std::ceil(f_lo_Hz * period_s)));
  const int last = std::max(first, int(std::floor(f_hi_Hz * period_s)));
  const int lines = last - first + 1;
  example->t_s.resize(samples);
  example->u.assign(samples, mean);
  const double amplitude = rms * std::sqrt(2.0 / lines);
  for (size_t i = 0; i < samples; ++i) {
    example->t_s[i] = double(i) / rate_Hz;
    for (int k = 0; k < lines; ++k) {
      const double schroeder = -kPi * k * (k + 1) / lines;
      example->u[i] +=
          amplitude * std::cos(2 * kPi * (first + k) * example->t_s[i] / period_s + schroeder);
    }
  }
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
